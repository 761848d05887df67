#!/usr/bin/env bash
# The validation sweep: the whole offline chain over drives nobody tuned on.
#   ./run sweep [--seeds 101-120] [--variants default,dense,four_lane] [--duration 60] [--out out/sweep]
# For each variant and seed: cooptraj-sim -> fusion_server batch of the three agents' raw
# recordings (deploy/config/sim_*.yaml) -> postprocess --map -> eval --min-points 20, of the fused
# and the refined table; then one table of every run and the distribution (mean, worst) of MOTA,
# HOTA, ID switches per minute, position RMSE and the plausibility figures
# (tools/sweep/summarize_sweep.py; everything it prints comes from the tools' JSON).
# Variants: default (the built-in scenario), dense (100 vehicles), four_lane (four lanes, 80 vehicles),
# urban (the urban scenario on the Karlsruhe road network: also turn movements per approach; not in the
# default list). Every stage takes the map frame and the RSU's pose from the drive's manifest.
# Seeds 1-5 are the development seeds; the default validation seeds 101-120 are never tuned on.
# Each drive's simulated sensor data (~340 MB) is deleted once its batch ran (--keep keeps it).
set -euo pipefail
BUILD="${1:?usage: run-sweep.sh BUILD_DIR [options]}"
shift
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BIN="$BUILD/bin"
CONFIG="$ROOT/deploy/config"
SEEDS="101-120"
VARIANTS="default,dense,four_lane"
DURATION=60
OUT="$ROOT/out/sweep"
KEEP=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seeds) SEEDS="$2"; shift 2 ;;
    --variants) VARIANTS="$2"; shift 2 ;;
    --duration) DURATION="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --keep) KEEP=1; shift ;;
    *) echo "run-sweep: unknown option '$1'" >&2; exit 2 ;;
  esac
done

seeds=()
IFS=',' read -ra parts <<<"$SEEDS"
for p in "${parts[@]}"; do
  if [[ "$p" =~ ^([0-9]+)-([0-9]+)$ ]]; then
    for ((s = BASH_REMATCH[1]; s <= BASH_REMATCH[2]; s++)); do seeds+=("$s"); done
  elif [[ "$p" =~ ^[0-9]+$ ]]; then
    seeds+=("$p")
  else
    echo "run-sweep: --seeds takes N, A-B or a comma list of them, not '$p'" >&2
    exit 2
  fi
done

variant_sets() {
  case "$1" in
    default | urban) ;;
    dense) echo "--set traffic.vehicles=100" ;;
    four_lane) echo "--set road.freeway.lanes=4 --set traffic.vehicles=80" ;;
    *) echo "run-sweep: unknown variant '$1' (default, dense, four_lane, urban)" >&2; return 2 ;;
  esac
}

mkdir -p "$OUT"
start=$(date +%s)
IFS=',' read -ra variants <<<"$VARIANTS"
for variant in "${variants[@]}"; do
  sets="$(variant_sets "$variant")"
  for seed in "${seeds[@]}"; do
    run="$OUT/$variant/seed_$seed"
    sim="$run/sim"
    rm -rf "$run"
    mkdir -p "$run"
    # shellcheck disable=SC2086
    scenario=default
    [[ $variant == urban ]] && scenario=urban
    "$BIN/cooptraj-sim" --scenario "$scenario" --duration "$DURATION" --seed "$seed" --out "$sim" --quiet $sets \
      >"$run/sim.log" 2>&1 || { cat "$run/sim.log" >&2; exit 1; }
    mapfile -t m < <("$ROOT/deploy/demo/manifest_frame.py" "$sim/manifest.yaml")
    origin=(--frame local_enu --origin-lat "${m[0]}" --origin-lon "${m[1]}" --origin-alt "${m[2]}")
    frame=(--set "map_frame.origin.latitude_deg=${m[0]}" --set "map_frame.origin.longitude_deg=${m[1]}"
      --set "map_frame.origin.altitude_m=${m[2]}")
    agent_frame=(--agent-set "map_frame.origin.latitude_deg=${m[0]}" --agent-set "map_frame.origin.longitude_deg=${m[1]}"
      --agent-set "map_frame.origin.altitude_m=${m[2]}" --agent-set "rsu:fixed_pose.latitude_deg=${m[3]}"
      --agent-set "rsu:fixed_pose.longitude_deg=${m[4]}" --agent-set "rsu:fixed_pose.altitude_m=${m[5]}"
      --agent-set "rsu:fixed_pose.yaw_deg=${m[6]}")
    "$BIN/fusion_server" batch -c "$CONFIG/sim_server.yaml" --set "world.map=$sim/map.osm" "${frame[@]}" \
      --set "output.directory=$run/fused" \
      --agent "$CONFIG/sim_cav1.yaml" --agent "$CONFIG/sim_cav2.yaml" --agent "$CONFIG/sim_rsu.yaml" \
      --agent-set "source.data_dir=$sim" "${agent_frame[@]}" >"$run/batch.log" 2>&1 || { cat "$run/batch.log" >&2; exit 1; }
    "$BIN/fusion_server" postprocess --in "$run/fused/tracks.csv" --out "$run/refined.csv" --map "$sim/map.osm" \
      "${origin[@]}" --report "$run/postprocess.json" -c "$CONFIG/postprocess.yaml" >"$run/postprocess.log" 2>&1 \
      || { cat "$run/postprocess.log" >&2; exit 1; }
    for stage in fused refined; do
      table="$run/fused/tracks.csv"
      [[ $stage == refined ]] && table="$run/refined.csv"
      "$BIN/fusion_server" eval --truth "$sim/truth_vehicles.csv" --min-points 20 --classes vehicles --tracks "$table" \
        --map "$sim/map.osm" "${origin[@]}" --out "$run/eval_$stage.json" --quiet >"$run/eval_$stage.log" 2>&1 ||
        { cat "$run/eval_$stage.log" >&2; exit 1; }
    done
    cp "$sim/manifest.yaml" "$run/manifest.yaml"
    [[ $KEEP -eq 1 ]] || rm -rf "$sim"
    echo "sweep: $variant seed $seed done [$(($(date +%s) - start)) s]"
  done
done
python3 "$ROOT/tools/sweep/summarize_sweep.py" "$OUT" --duration "$DURATION" | tee "$OUT/summary.txt"
