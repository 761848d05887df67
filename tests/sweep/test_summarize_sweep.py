#!/usr/bin/env python3
"""tools/sweep/summarize_sweep.py on a hand-made sweep folder: per-run lines,
ID switches per minute, goal misses and the worst case come from the JSON it reads.
Usage: test_summarize_sweep.py SOURCE_ROOT
"""

import json
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(sys.argv.pop(1)).resolve() if len(sys.argv) > 1 else Path(__file__).resolve().parents[2]
SUMMARY = ROOT / "tools" / "sweep" / "summarize_sweep.py"


def eval_json(mota, idsw, rmse, jerk=0.001, accel=0.0):
    plaus = {"jerk_beyond_share": jerk, "accel_out_of_range_share": accel, "jerk_sign_inversions_per_s": 0.2,
             "overlapping_pairs": 0}
    return {"MOTA": mota, "HOTA": 0.8, "id_switches": idsw, "errors": {"position_rmse_m": rmse},
            "plausibility": {"tracks": plaus, "truth": dict(plaus, accel_out_of_range_share=0.0)}}


class Summary(unittest.TestCase):
    def run_summary(self, runs, duration=60):
        with tempfile.TemporaryDirectory() as tmp:
            for (variant, seed), (fused, refined) in runs.items():
                d = Path(tmp) / variant / f"seed_{seed}"
                d.mkdir(parents=True)
                (d / "eval_fused.json").write_text(json.dumps(fused))
                (d / "eval_refined.json").write_text(json.dumps(refined))
            out = Path(tmp) / "figures.json"
            result = subprocess.run([sys.executable, str(SUMMARY), tmp, "--duration", str(duration), "--json", str(out)],
                                    capture_output=True, text=True)
            figures = json.loads(out.read_text()) if out.exists() else None
            return result, figures

    def test_every_run_is_listed_with_its_misses_and_the_worst_case(self):
        result, figures = self.run_summary({
            ("default", 101): (eval_json(0.9, 5, 0.3), eval_json(0.95, 1, 0.25)),
            ("default", 102): (eval_json(0.8, 9, 0.4), eval_json(0.85, 6, 0.35, jerk=0.02)),
        }, duration=120)
        self.assertEqual(result.returncode, 0, result.stderr)
        lines = result.stdout.splitlines()
        run_101 = next(l for l in lines if l.startswith("default") and " 101 " in l)
        run_102 = next(l for l in lines if l.startswith("default") and " 102 " in l)
        self.assertIn("all goals", run_101)
        self.assertIn("misses MOTA, idsw_per_min, rmse_m, jerk_share", run_102)
        self.assertEqual(figures["default"]["102"]["idsw_per_min"], 3.0)  # 6 switches in 2 minutes
        summary = next(l for l in lines if l.strip().startswith("default") and "runs:" in l)
        self.assertIn("MOTA 0.900 / 0.850 (1/2)", summary)
        self.assertIn("idsw_per_min 1.8 / 3.0 (1/2)", summary)

    def test_turn_movements_are_judged_only_where_the_truth_has_junction_passages(self):
        urban = dict(eval_json(0.95, 1, 0.25), turn_movements={"truth_passages": 20, "counted": 18, "accuracy": 0.9})
        freeway = dict(eval_json(0.95, 1, 0.25), turn_movements={"truth_passages": 0, "counted": 0, "accuracy": 1.0})
        result, figures = self.run_summary({("urban", 1): (urban, urban), ("default", 1): (freeway, freeway)})
        self.assertEqual(result.returncode, 0, result.stderr)
        lines = result.stdout.splitlines()
        self.assertIn("misses turn_share", next(l for l in lines if l.startswith("urban")))
        self.assertIn("all goals", next(l for l in lines if l.startswith("default")))
        self.assertIsNone(figures["default"]["1"]["turn_share"])
        summary = next(l for l in lines if l.strip().startswith("urban") and "runs:" in l)
        self.assertIn("turn_share 90.0% / 90.0% (0/1)", summary)
        self.assertNotIn("turn_share", next(l for l in lines if l.strip().startswith("default") and "runs:" in l))

    def test_the_people_are_judged_only_where_the_truth_has_them(self):
        people = dict(eval_json(0.95, 1, 0.25), class_groups={"persons": {"GT": 300, "recall": 0.6}})
        result, figures = self.run_summary({("urban", 1): (people, people),
                                            ("default", 1): (eval_json(0.95, 1, 0.25),) * 2})
        self.assertEqual(result.returncode, 0, result.stderr)
        lines = result.stdout.splitlines()
        self.assertIn("misses persons_recall", next(l for l in lines if l.startswith("urban")))
        self.assertIn("all goals", next(l for l in lines if l.startswith("default")))
        self.assertEqual(figures["urban"]["1"]["persons_recall"], 0.6)
        self.assertIsNone(figures["default"]["1"]["persons_recall"])

    def test_the_urban_variant_is_judged_by_the_city_goals(self):
        # MOTA 0.87, 2.5 switches per minute, RMSE 0.33 m: the urban goals (>= 0.85, <= 3, <= 0.35) are met,
        # the freeway's (>= 0.90, <= 2, <= 0.30) are not.
        figures = eval_json(0.87, 5, 0.33)
        result, _ = self.run_summary({("urban", 1): (figures, figures), ("default", 1): (figures, figures)},
                                     duration=120)
        self.assertEqual(result.returncode, 0, result.stderr)
        lines = result.stdout.splitlines()
        self.assertIn("all goals", next(l for l in lines if l.startswith("urban")))
        self.assertIn("misses MOTA, idsw_per_min, rmse_m", next(l for l in lines if l.startswith("default")))
        summary = next(l for l in lines if l.strip().startswith("all") and "runs:" in l)
        self.assertIn("MOTA 0.870 / 0.870 (1/2)", summary)

    def test_an_empty_sweep_fails(self):
        result, _ = self.run_summary({})
        self.assertEqual(result.returncode, 1)
        self.assertIn("no finished run", result.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
