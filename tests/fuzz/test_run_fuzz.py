#!/usr/bin/env python3
"""tools/fuzz/run_fuzz.py on stand-in fuzzers (shell scripts printing what libFuzzer prints).

A temporary build folder holds a CTestTestfile.cmake with `fuzz.*` tests in
cooptraj_add_fuzzer's form; the runner must run each stand-in with its corpus,
seeds and -max_len, report executions and results in the table and in
summary.json, keep an earlier target's entry when run for some targets only,
and exit non-zero naming the artefact of a crash, a leak, a timeout or an
out-of-memory.
Usage: test_run_fuzz.py SOURCE_ROOT
"""

import json
import os
import shutil
import stat
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(sys.argv.pop(1)).resolve() if len(sys.argv) > 1 else Path(__file__).resolve().parents[2]
RUNNER = ROOT / "tools" / "fuzz" / "run_fuzz.py"

# A stand-in fuzzer: records its arguments, prints libFuzzer's final stats;
# with MODE=crash|leak|timeout|oom writes an artefact and fails as libFuzzer does.
FAKE = """#!/bin/sh
echo "$@" > "$0.args"
prefix=""
for a in "$@"; do case "$a" in -artifact_prefix=*) prefix="${a#-artifact_prefix=}";; esac; done
case "@MODE@" in
  ok) echo "Done 1234 runs in 1 second(s)"; echo "stat::number_of_executed_units: 1234";
      echo "stat::average_exec_per_sec:     617"; echo "stat::peak_rss_mb:              40"; exit 0;;
  crash) echo "==1== ERROR: AddressSanitizer: heap-buffer-overflow"; f="${prefix}crash-abc";;
  leak) echo "==1==ERROR: LeakSanitizer: detected memory leaks"; f="${prefix}leak-abc";;
  timeout) echo "==1== ERROR: libFuzzer: timeout after 11 seconds"; f="${prefix}timeout-abc";;
  oom) echo "==1== ERROR: libFuzzer: out-of-memory (used: 1100Mb; limit: 1024Mb)"; f="${prefix}oom-abc";;
esac
: > "$f"
echo "artifact_prefix='$prefix'; Test unit written to $f"
echo "stat::number_of_executed_units: 77"
exit 1
"""


class RunFuzz(unittest.TestCase):
    def setUp(self):
        self.dir = Path(tempfile.mkdtemp(prefix="cooptraj_run_fuzz_"))
        (self.dir / "seeds").mkdir()
        (self.dir / "seeds" / "one").write_text("x")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def build(self, modes):
        """A build folder whose ctest has one fuzz test per (name, mode)."""
        lines = []
        for name, mode in modes.items():
            fake = self.dir / f"{name}.sh"
            fake.write_text(FAKE.replace("@MODE@", mode))
            fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
            lines.append(
                f'add_test([=[fuzz.{name}]=] "cmake" "-DFUZZER={fake}" "-DCORPUS={self.dir}/fuzz/{name}" '
                f'"-DSECONDS=10" "-DMAX_LEN=512" "-DSEEDS={self.dir}/seeds;{self.dir}/missing" "-P" "x.cmake")')
            lines.append(f'set_tests_properties([=[fuzz.{name}]=] PROPERTIES LABELS "fuzz")')
        (self.dir / "CTestTestfile.cmake").write_text("\n".join(lines) + "\n")

    def run_fuzz(self, **env):
        return subprocess.run([sys.executable, str(RUNNER), str(self.dir), "3"], capture_output=True, text=True,
                              env=dict(os.environ, FUZZ_BUILD="0", **env))

    def summary(self):
        return {t["target"]: t for t in json.loads((self.dir / "fuzz" / "summary.json").read_text())["targets"]}

    def test_clean_runs_pass_and_are_summarised(self):
        self.build({"fuzz_a": "ok", "fuzz_b": "ok"})
        r = self.run_fuzz()
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        s = self.summary()
        self.assertEqual(s["fuzz_a"]["executions"], 1234)
        self.assertEqual(s["fuzz_a"]["exec_per_s"], 617)
        self.assertEqual(s["fuzz_a"]["result"], "ok")
        self.assertIn("fuzz_b", r.stdout)
        args = (self.dir / "fuzz_a.sh.args").read_text().split()
        self.assertIn("-max_total_time=3", args)
        self.assertIn("-max_len=512", args)
        self.assertIn(f"{self.dir}/fuzz/fuzz_a", args)
        self.assertIn(f"{self.dir}/seeds", args)
        self.assertNotIn(f"{self.dir}/missing", args)

    def test_runs_limit_and_a_subset_keep_the_other_entries(self):
        self.build({"fuzz_a": "ok", "fuzz_b": "ok"})
        self.assertEqual(self.run_fuzz().returncode, 0)
        r = self.run_fuzz(FUZZ_RUNS="1000000", FUZZ_TARGETS="^fuzz_b$")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("-runs=1000000", (self.dir / "fuzz_b.sh.args").read_text().split())
        s = self.summary()
        self.assertEqual(s["fuzz_b"]["limit"], "-runs=1000000")
        self.assertEqual(s["fuzz_a"]["limit"], "-max_total_time=3")

    def test_every_failure_kind_fails_the_run_and_names_its_artefact(self):
        for mode in ("crash", "leak", "timeout", "oom"):
            with self.subTest(mode=mode):
                self.build({"fuzz_ok": "ok", "fuzz_bad": mode})
                r = self.run_fuzz()
                self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
                artefact = f"{self.dir}/fuzz/fuzz_bad/{mode}-abc"
                self.assertIn(f"fuzz_bad: {mode}: {artefact}", r.stderr)
                self.assertEqual(self.summary()["fuzz_bad"]["result"], mode)
                self.assertEqual(self.summary()["fuzz_ok"]["result"], "ok")


if __name__ == "__main__":
    unittest.main()
