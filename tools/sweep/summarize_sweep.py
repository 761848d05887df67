#!/usr/bin/env python3
"""Summarises a validation sweep (tools/sweep/run-sweep.sh): one line per run and the
distribution over the runs of each variant and of all of them.

It only reads what the C++ tools wrote (eval_fused.json, eval_refined.json of
`fusion_server eval`; their `plausibility` objects) and prints it; it computes no
metric of its own beyond counts per minute, means and worst cases.

Usage: summarize_sweep.py SWEEP_DIR --duration SECONDS [--json OUT]
"""

import argparse
import json
import statistics
import sys
from pathlib import Path

# The goals of the tracking issue, checked on every run (refined table).
# turn_share: the refined tracks' turn movements per approach (eval --map), where the truth has passages
# through junctions (the urban variant), else None and not judged.
# MOTA, ID switches and RMSE are the vehicles' (eval --classes vehicles); persons_recall: the pedestrians' and
# cyclists' recall where the truth has them (the urban variant), else None and not judged.
GOALS = {"MOTA": (">=", 0.90), "idsw_per_min": ("<=", 2.0), "rmse_m": ("<=", 0.30),
         "jerk_share": ("<=", 0.005), "accel_share": ("<=", 0.0), "turn_share": (">=", 0.95),
         "persons_recall": (">=", 0.70)}
# A variant with goals of its own: the urban scenario's issue (city streets) asks for these.
VARIANT_GOALS = {"urban": {"MOTA": (">=", 0.85), "idsw_per_min": ("<=", 3.0), "rmse_m": ("<=", 0.35)}}


def goals_of(variant: str) -> dict:
    return {**GOALS, **VARIANT_GOALS.get(variant, {})}


def run_figures(run_dir: Path, duration_s: float) -> dict:
    fused = json.loads((run_dir / "eval_fused.json").read_text())
    refined = json.loads((run_dir / "eval_refined.json").read_text())
    minutes = duration_s / 60.0
    p = refined["plausibility"]["tracks"]
    turns = refined.get("turn_movements")
    persons = refined.get("class_groups", {}).get("persons")
    return {
        "fused_MOTA": fused["MOTA"],
        "fused_idsw": fused["id_switches"],
        "MOTA": refined["MOTA"],
        "HOTA": refined["HOTA"],
        "idsw": refined["id_switches"],
        "idsw_per_min": refined["id_switches"] / minutes,
        "rmse_m": refined["errors"]["position_rmse_m"],
        "jerk_share": p["jerk_beyond_share"],
        "accel_share": p["accel_out_of_range_share"],
        "sign_inv_per_s": p["jerk_sign_inversions_per_s"],
        "overlaps": p["overlapping_pairs"],
        "truth_accel_share": refined["plausibility"]["truth"]["accel_out_of_range_share"],
        "turn_share": turns["accuracy"] if turns and turns["truth_passages"] > 0 else None,
        "persons_recall": persons["recall"] if persons and persons["GT"] > 0 else None,
    }


def meets(name: str, value, variant: str) -> bool:
    if value is None:
        return True
    op, bound = goals_of(variant)[name]
    return value >= bound if op == ">=" else value <= bound


def worst(name: str, values):
    op, _ = GOALS.get(name, ("<=", 0))
    return min(values) if op == ">=" else max(values)


COLUMNS = [("fused_MOTA", "{:.3f}"), ("fused_idsw", "{:d}"), ("MOTA", "{:.3f}"), ("HOTA", "{:.3f}"), ("idsw", "{:d}"),
           ("idsw_per_min", "{:.1f}"), ("rmse_m", "{:.3f}"), ("jerk_share", "{:.2%}"), ("accel_share", "{:.2%}"),
           ("sign_inv_per_s", "{:.2f}"), ("overlaps", "{:d}"), ("turn_share", "{:.1%}"), ("persons_recall", "{:.3f}")]


def cell(fmt: str, value) -> str:
    return "-" if value is None else fmt.format(value)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep", type=Path)
    parser.add_argument("--duration", type=float, required=True, help="simulated seconds per drive")
    parser.add_argument("--json", type=Path, help="also write the figures as JSON")
    args = parser.parse_args()
    runs = {}
    for variant_dir in sorted(p for p in args.sweep.iterdir() if p.is_dir()):
        for run_dir in sorted(variant_dir.glob("seed_*"), key=lambda p: int(p.name[5:])):
            if (run_dir / "eval_refined.json").exists():
                runs.setdefault(variant_dir.name, {})[int(run_dir.name[5:])] = run_figures(run_dir, args.duration)
    if not runs:
        print(f"summarize_sweep: no finished run under {args.sweep}", file=sys.stderr)
        return 1
    header = f"{'variant':10} {'seed':>5} " + " ".join(f"{name:>12}" for name, _ in COLUMNS)
    print("per run (fused_* = before post-processing; the rest after):")
    print(header)
    for variant, by_seed in runs.items():
        for seed, f in by_seed.items():
            misses = [n for n in GOALS if not meets(n, f[n], variant)]
            cells = " ".join(f"{cell(fmt, f[name]):>12}" for name, fmt in COLUMNS)
            print(f"{variant:10} {seed:>5} {cells}  {'misses ' + ', '.join(misses) if misses else 'all goals'}")
    print("\ndistribution (mean / worst) and runs meeting each goal:")
    # Each run is judged by its own variant's goals, in "all" too.
    groups = [(v, [(v, f) for f in by.values()]) for v, by in runs.items()]
    groups.append(("all", [(v, f) for v, by in runs.items() for f in by.values()]))
    for name, judged in groups:
        figures = [f for _, f in judged]
        parts = []
        for goal in GOALS:
            values = [(v, f[goal]) for v, f in judged if f[goal] is not None]
            if not values:
                continue
            fmt = dict(COLUMNS)[goal]
            numbers = [x for _, x in values]
            parts.append(f"{goal} {fmt.format(statistics.mean(numbers))} / {fmt.format(worst(goal, numbers))}"
                         f" ({sum(meets(goal, x, v) for v, x in values)}/{len(values)})")
        hota = statistics.mean(f["HOTA"] for f in figures)
        print(f"  {name:10} {len(figures):>3} runs: HOTA {hota:.3f}; " + "; ".join(parts))
    if args.json:
        args.json.write_text(json.dumps({v: {str(s): f for s, f in by.items()} for v, by in runs.items()}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
