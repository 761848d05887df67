#!/usr/bin/env bash
# Runs every benchmark program of a build and summarises them.
#   bench/run-benchmarks.sh <build_dir> [extra Google Benchmark flags...]
# Each <build_dir>/bin/bench_* writes <build_dir>/bench/<name>.json; then
# cooptraj_bench_summary writes <build_dir>/bench/summary.json and prints the
# table. Any <build_dir>/bench/extra/*.json (lists of records written by other
# tools) is merged in. Exits non-zero when a benchmark fails.
# Environment: BENCH_MIN_TIME (default 0.2) [s of measurement per case].
set -euo pipefail

if [[ $# -lt 1 ]]; then
  echo "usage: $0 <build_dir> [benchmark flags...]" >&2
  exit 2
fi
BUILD_DIR="$(cd "$1" && pwd)"
shift
BIN_DIR="$BUILD_DIR/bin"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT_DIR="$BUILD_DIR/bench"
SUMMARY_TOOL="$BIN_DIR/cooptraj_bench_summary"
MIN_TIME="${BENCH_MIN_TIME:-0.2}"

if [[ ! -x "$SUMMARY_TOOL" ]]; then
  echo "run-benchmarks: $SUMMARY_TOOL is missing (built with COOPTRAJ_BUILD_BENCHMARKS=ON?)" >&2
  exit 2
fi
shopt -s nullglob
benches=("$BIN_DIR"/bench_*)
shopt -u nullglob
if [[ ${#benches[@]} -eq 0 ]]; then
  echo "run-benchmarks: no bench_* programs in $BIN_DIR" >&2
  exit 2
fi

mkdir -p "$OUT_DIR"
# Records written by benchmarks of this run only (they write into extra/).
rm -rf "$OUT_DIR/extra"
mkdir -p "$OUT_DIR/extra"
outputs=()
failed=()
for bench in "${benches[@]}"; do
  [[ -f "$bench" && -x "$bench" ]] || continue
  name="$(basename "$bench")"
  out="$OUT_DIR/$name.json"
  rm -f "$out"
  echo "== $name" >&2
  # Console progress goes to stderr so stdout carries only the summary table.
  if "$bench" --benchmark_format=json --benchmark_out="$out" --benchmark_out_format=json \
    --benchmark_min_time="$MIN_TIME" "$@" >/dev/null; then
    outputs+=("$out")
  else
    echo "run-benchmarks: $name failed (exit $?)" >&2
    failed+=("$name")
    # A partial output still carries the cases that ran.
    if [[ -s "$out" ]]; then outputs+=("$out"); fi
  fi
done

# sim_realtime_factor: simulated seconds per wall second of cooptraj-sim on the
# default scenario (3 agents, BENCH_SIM_SECONDS, default 60: the demo's drive), 2 LiDAR
# threads against 1 thread in the same run.
SIM="$BIN_DIR/cooptraj-sim"
if [[ -x "$SIM" ]]; then
  sim_seconds="${BENCH_SIM_SECONDS:-60}"
  sim_tmp="$(mktemp -d)"
  rate_of() {  # command... -> sim_seconds per wall second the command took
    local start end
    start=$(date +%s.%N)
    "$@" >/dev/null
    end=$(date +%s.%N)
    awk -v s="$sim_seconds" -v a="$start" -v b="$end" 'BEGIN { printf "%.4f", s / (b - a) }'
  }
  ratio_record() {  # file name unit baseline value baseline_value: one summary record, ratio = value / baseline
    local ratio
    ratio=$(awk -v a="$4" -v b="$6" 'BEGIN { printf "%.4f", a / b }')
    cat >"$1" <<JSON
[{"name": "$2", "value": $4, "unit": "$3", "baseline": "$5",
  "baseline_value": $6, "ratio": $ratio}]
JSON
  }
  sim_rate() {  # threads -> simulated seconds per wall second
    rate_of "$SIM" --scenario default --duration "$sim_seconds" --seed 1 --threads "$1" --quiet --out "$sim_tmp/t$1"
  }
  echo "== cooptraj-sim ($sim_seconds s of the default scenario, 1 and 2 threads)" >&2
  if one=$(sim_rate 1) && two=$(sim_rate 2); then
    ratio_record "$OUT_DIR/extra/sim.json" sim_realtime_factor "sim s/wall s" "$two" one_thread "$one"
  else
    echo "run-benchmarks: cooptraj-sim failed" >&2
    failed+=("cooptraj-sim")
  fi
  # batch_realtime_factor: drive seconds per wall second of `fusion_server batch`
  # over the raw sensor recordings of the two CAVs (detection + fusion + world
  # model + tables), agents in parallel against one agent at a time.
  SERVER="$BIN_DIR/fusion_server"
  if [[ -x "$SERVER" && -f "$sim_tmp/t2/manifest.yaml" ]]; then
    batch_rate() {  # agent threads -> drive seconds per wall second
      rate_of "$SERVER" batch -c "$ROOT/deploy/config/sim_server.yaml" --set "output.directory=$sim_tmp/batch$1" \
        --set "world.map=$sim_tmp/t2/map.osm" --set log.level=warn --agent "$ROOT/deploy/config/sim_cav1.yaml" \
        --agent "$ROOT/deploy/config/sim_cav2.yaml" --agent-set "source.data_dir=$sim_tmp/t2" \
        --agent-set log.level=warn --agent-threads "$1"
    }
    echo "== fusion_server batch (two CAVs, $sim_seconds s: agents in parallel and one at a time)" >&2
    if serial=$(batch_rate 1) && parallel=$(batch_rate 2); then
      ratio_record "$OUT_DIR/extra/batch.json" batch_realtime_factor "drive s/wall s" "$parallel" \
        agents_one_at_a_time "$serial"
    else
      echo "run-benchmarks: fusion_server batch failed" >&2
      failed+=("fusion_server batch")
    fi
  fi
  # map_build_realtime_factor: drive seconds per wall second of `fusion_server map build` over cav1's drive
  # (decode, detection, deskew, NDT, pose filter, free-space check, tiles), next to the same build with PCL's
  # NDT settings at their defaults (no downsampling of the scan: 0.1 m voxels; 35 iterations).
  TOOLS="$BIN_DIR/cooptraj-tools"
  if [[ -x "$TOOLS" && -f "$sim_tmp/t2/manifest.yaml" ]]; then
    map_rate() {  # extra --map-set options... -> drive seconds per wall second
      rate_of "$TOOLS" map build -c "$ROOT/deploy/config/sim_cav1.yaml" --set "source.data_dir=$sim_tmp/t2" \
        --set log.level=warn --out "$sim_tmp/map" "$@"
    }
    echo "== fusion_server map build (cav1, $sim_seconds s: defaults and PCL's NDT defaults)" >&2
    if ours=$(map_rate) && reference=$(map_rate --map-set map_build.matcher.source_voxel_m=0.1 \
      --map-set map_build.matcher.max_iterations=35); then
      ratio_record "$OUT_DIR/extra/map_build.json" map_build_realtime_factor "drive s/wall s" "$ours" \
        pcl_ndt_defaults "$reference"
    else
      echo "run-benchmarks: fusion_server map build failed" >&2
      failed+=("fusion_server map build")
    fi
  fi
  rm -rf "$sim_tmp"
fi

# dds_record_*: sustained recording through the real `cooptraj-bag record`
# (bursts from a writer, both vendors, small and 16 KiB samples), the
# reliable_keep_all profile next to keep-last reliable; loss counted exactly.
RECORD="$BIN_DIR/cooptraj_bench_record"
if [[ -x "$RECORD" ]]; then
  echo "== cooptraj-bag record (DDS bursts: keep-all against keep-last, both vendors)" >&2
  if ! "$RECORD" --bag-bin "$BIN_DIR/cooptraj-bag" --out "$OUT_DIR/extra/record.json"; then
    echo "run-benchmarks: cooptraj_bench_record failed" >&2
    failed+=("cooptraj_bench_record")
  fi
fi

# soak_*: the fusion server under 100 agents x 50 boxes at 10 Hz over real DDS on loopback (10 agents per
# process) for BENCH_SOAK_SECONDS (default 600): tick p99 (the server's histogram, after 60 s of warm-up),
# frames lost, resident memory growth after warm-up. No baseline: these are limits (p99 < 100 ms, 0 lost).
SOAK="$BIN_DIR/cooptraj-soak"
if [[ -x "$SOAK" ]]; then
  soak_seconds="${BENCH_SOAK_SECONDS:-600}"
  soak_tmp="$(mktemp -d)"
  echo "== cooptraj-soak (100 agents x 50 boxes at 10 Hz, $soak_seconds s)" >&2
  "$SOAK" --agents 100 --per-process 10 --boxes 50 --rate 10 --duration "$soak_seconds" \
    --warmup "$(awk -v d="$soak_seconds" 'BEGIN { print (d > 120 ? 60 : d / 3) }')" --out "$soak_tmp" \
    --json "$soak_tmp/soak.json" --fastdds-profiles "$ROOT/deploy/dds/fastdds_profiles.xml" >/dev/null &&
    soak_ok=1 || {
    soak_ok=0
    echo "run-benchmarks: cooptraj-soak failed or a limit did not hold (see $soak_tmp)" >&2
    failed+=("cooptraj-soak")
  }
  if [[ -f "$soak_tmp/soak.json" ]]; then
    /usr/bin/python3 - "$soak_tmp/soak.json" "$OUT_DIR/extra/soak.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
rec = lambda name, value, unit: {"name": name, "value": value, "unit": unit, "baseline": None,
                                 "baseline_value": None, "ratio": None}
json.dump([rec("soak_tick_p99_ms", r["tick_p99_ms_at_most"], "ms (bucket bound)"),
           rec("soak_frames_lost", r["frames_lost"] + r["server_dropped_or_rejected"], "frames"),
           rec("soak_rss_growth_mib_per_min", r["rss_mib_per_minute"], "MiB/min")], open(sys.argv[2], "w"))
PY
  fi
  if [[ $soak_ok -eq 1 ]]; then rm -rf "$soak_tmp"; fi
fi

shopt -s nullglob
extras=("$OUT_DIR"/extra/*.json)
shopt -u nullglob
summary_args=(--out "$OUT_DIR/summary.json")
for extra in "${extras[@]}"; do summary_args+=(--extra "$extra"); done
status=0
if [[ ${#outputs[@]} -gt 0 || ${#extras[@]} -gt 0 ]]; then
  "$SUMMARY_TOOL" "${summary_args[@]}" "${outputs[@]}" || status=$?
  if [[ $status -le 1 ]]; then echo "wrote $OUT_DIR/summary.json" >&2; fi
fi

if [[ ${#failed[@]} -gt 0 ]]; then
  echo "run-benchmarks: failed: ${failed[*]}" >&2
  exit 1
fi
exit "$status"
