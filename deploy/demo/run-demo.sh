#!/usr/bin/env bash
# The main job (until the full pipeline lands: the DDS vertical slice).
# Starts a fusion_server (Fast DDS) and two edge_agents, CAV1 on Fast DDS and
# CAV2 on Cyclone DDS, all on loopback; the server writes the map-frame table.
# Usage: deploy/demo/run-demo.sh <build_dir> [--speed X] [--out DIR] [--domain N]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${1:?usage: run-demo.sh <build_dir> [--speed X] [--out DIR] [--domain N]}"
shift
SPEED=1.0
OUT="$ROOT/out/demo"
DOMAIN="${COOPTRAJ_DEMO_DOMAIN:-42}"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --speed) SPEED="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --domain) DOMAIN="$2"; shift 2 ;;
    *) echo "run-demo: unknown option $1" >&2; exit 2 ;;
  esac
done
BIN="$BUILD_DIR/bin"
SLICE="$ROOT/deploy/demo/slice"
mkdir -p "$OUT"
LOGS="$OUT/logs"
mkdir -p "$LOGS"

pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT INT TERM

echo "demo: fusion_server + cav1 (Fast DDS) + cav2 (Cyclone DDS) on loopback domain $DOMAIN, speed x$SPEED"
"$BIN/fusion_server" -c "$SLICE/server.yaml" --set "dds.domain_id=$DOMAIN" --set "output.directory=$OUT" \
  >"$LOGS/fusion_server.log" 2>&1 &
server=$!
pids+=("$server")
for cav in cav1 cav2; do
  "$BIN/edge_agent" -c "$SLICE/$cav.yaml" --set "dds.domain_id=$DOMAIN" --set "source.speed=$SPEED" \
    >"$LOGS/$cav.log" 2>&1 &
  pids+=("$!")
done

status=0
for p in "${pids[@]:1}"; do wait "$p" || status=$?; done
wait "$server" || status=$?
pids=()
if [[ $status -ne 0 ]]; then
  echo "demo: a process failed (exit $status); logs in $LOGS" >&2
  tail -n 5 "$LOGS"/*.log >&2
  exit "$status"
fi
tail -n 4 "$LOGS/fusion_server.log" | sed 's/^.*\] /  /'
echo "demo: output in $OUT (detections.csv, summary.json, logs/)"
