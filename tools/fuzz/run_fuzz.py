#!/usr/bin/env python3
"""Runs every libFuzzer harness of a build, one after the other, on its persistent corpus.

    tools/fuzz/run_fuzz.py <build_dir> [seconds_per_target]

The harnesses and their settings (binary, corpus build/fuzz/<name>, seeds,
-max_len) are the ctest tests labelled `fuzz` (cooptraj_add_fuzzer registers
them), so this runs exactly what CI's short runs run, only longer. Each target
runs for SECONDS (default 60) or, with FUZZ_RUNS=N, for N executions
(-runs=N). Prints a table (target, executions, exec/s, corpus size, result),
writes <build_dir>/fuzz/summary.json (the last run of every target: a run of
some targets replaces only their entries) and each run's log to
<build_dir>/fuzz/logs/<name>.log. Exits 1 when any target crashed, leaked,
timed out or ran out of memory, naming the artefact file libFuzzer wrote.
Environment: FUZZ_RUNS (executions per target instead of seconds),
FUZZ_TARGETS (regular expression: only the targets whose name matches),
FUZZ_BUILD=0 (run the harnesses as built, without building first),
JOBS (build parallelism).
"""

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

# libFuzzer's limits per input, as in cmake/run-fuzzer.cmake.
RSS_LIMIT_MB = 1024
TIMEOUT_S = 10


def fuzz_targets(build_dir: Path):
    """The fuzz.<name> ctest tests as {name, binary, corpus, seeds, max_len}."""
    out = subprocess.run(["ctest", "-L", "fuzz", "-N", "--show-only=json-v1"], cwd=build_dir,
                         check=True, capture_output=True, text=True).stdout
    targets = []
    for test in json.loads(out).get("tests", []):
        defs = {}
        for arg in test.get("command", []):
            m = re.match(r"-D(FUZZER|CORPUS|SEEDS|MAX_LEN)=(.*)", arg)
            if m:
                defs[m.group(1)] = m.group(2)
        if "FUZZER" not in defs:
            continue
        targets.append({
            "name": test["name"].removeprefix("fuzz."),
            "binary": defs["FUZZER"],
            "corpus": defs["CORPUS"],
            "seeds": [s for s in defs.get("SEEDS", "").split(";") if s],
            "max_len": int(defs.get("MAX_LEN", "0") or 0),
        })
    return targets


def classify(log: str, rc: int):
    """(result, artefact) of one libFuzzer run from its log and exit status."""
    m = re.findall(r"Test unit written to (\S+)", log)
    artefact = m[-1] if m else ""
    if rc == 0 and not artefact:
        return "ok", ""
    if "ERROR: LeakSanitizer" in log:
        return "leak", artefact
    if "ERROR: libFuzzer: timeout" in log:
        return "timeout", artefact
    if "out-of-memory" in log:
        return "oom", artefact
    if artefact or "ERROR:" in log or "runtime error" in log:
        return "crash", artefact
    return f"failed (exit {rc})", artefact


def stat(log: str, key: str) -> int:
    m = re.findall(rf"stat::{key}:\s+(\d+)", log)
    return int(m[-1]) if m else 0


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    build_dir = Path(sys.argv[1]).resolve()
    seconds = int(sys.argv[2]) if len(sys.argv) > 2 else 60
    runs = int(os.environ.get("FUZZ_RUNS", "0") or 0)
    only = re.compile(os.environ.get("FUZZ_TARGETS", ".*"))
    targets = [t for t in fuzz_targets(build_dir) if only.search(t["name"])]
    if not targets:
        print(f"run_fuzz: no fuzz targets in {build_dir} (is clang++ installed?)", file=sys.stderr)
        return 2
    if os.environ.get("FUZZ_BUILD", "1") != "0":
        jobs = ["--parallel", os.environ["JOBS"]] if os.environ.get("JOBS") else []
        subprocess.run(["cmake", "--build", str(build_dir), *jobs, "--target", *[t["name"] for t in targets]],
                       check=True)
    logs = build_dir / "fuzz" / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1")
    results = []
    for t in targets:
        corpus = Path(t["corpus"])
        corpus.mkdir(parents=True, exist_ok=True)
        cmd = [t["binary"], f"-rss_limit_mb={RSS_LIMIT_MB}", f"-timeout={TIMEOUT_S}", "-print_final_stats=1",
               f"-artifact_prefix={corpus}/"]
        cmd.append(f"-runs={runs}" if runs > 0 else f"-max_total_time={seconds}")
        if t["max_len"] > 0:
            cmd.append(f"-max_len={t['max_len']}")
        cmd += [str(corpus), *[s for s in t["seeds"] if Path(s).exists()]]
        print(f"run_fuzz: {t['name']} ...", flush=True)
        start = time.monotonic()
        proc = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              errors="replace")
        wall = time.monotonic() - start
        (logs / f"{t['name']}.log").write_text(proc.stdout)
        result, artefact = classify(proc.stdout, proc.returncode)
        execs = stat(proc.stdout, "number_of_executed_units")
        results.append({
            "target": t["name"],
            "executions": execs,
            "exec_per_s": stat(proc.stdout, "average_exec_per_sec"),
            "limit": f"-runs={runs}" if runs > 0 else f"-max_total_time={seconds}",
            "seconds": round(wall, 1),
            "corpus_files": sum(1 for p in corpus.iterdir() if p.is_file() and not re.match(
                r"(crash|leak|timeout|oom|slow-unit)-", p.name)),
            "peak_rss_mb": stat(proc.stdout, "peak_rss_mb"),
            "result": result,
            "artefact": artefact,
            "log": str(logs / f"{t['name']}.log"),
        })
    # The summary keeps the last run of every target: a run of some targets
    # (FUZZ_TARGETS) replaces theirs and leaves the others' as they were.
    summary = build_dir / "fuzz" / "summary.json"
    previous = []
    if summary.exists():
        try:
            previous = json.loads(summary.read_text()).get("targets", [])
        except (json.JSONDecodeError, AttributeError):
            previous = []
    ran = {r["target"] for r in results}
    known = {t["name"] for t in fuzz_targets(build_dir)}
    merged = [r for r in previous if r.get("target") in known and r.get("target") not in ran] + results
    merged.sort(key=lambda r: r["target"])
    summary.write_text(json.dumps({"targets": merged}, indent=2) + "\n")
    print(f"\n{'target':<22} {'executions':>12} {'exec/s':>8} {'corpus':>7}  result")
    for r in results:
        print(f"{r['target']:<22} {r['executions']:>12,} {r['exec_per_s']:>8,} {r['corpus_files']:>7}  {r['result']}"
              + (f"  {r['artefact']}" if r["artefact"] else ""))
    print(f"\nsummary: {summary}")
    bad = [r for r in results if r["result"] != "ok"]
    for r in bad:
        print(f"run_fuzz: {r['target']}: {r['result']}: {r['artefact'] or r['log']}", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
