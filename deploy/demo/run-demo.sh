#!/usr/bin/env bash
# The main job on a simulated drive (the built-in default scenario, or --scenario NAME):
#  1. cooptraj-sim simulates 60 s of freeway (or urban) traffic with CAV1, CAV2 and an RSU
#     (VLP-32C pcap, INS / NovAtel / NMEA, CAN logs, Lanelet2 map, ground truth);
#  2. three edge_agents replay their agent's recordings at --speed, detect and
#     publish over DDS on loopback (cav1 and rsu on Fast DDS, cav2 on Cyclone DDS);
#     a fusion_server fuses, tracks, applies the world model and writes the table;
#     cooptraj-bag records the DDS traffic;
#  3. fusion_server postprocess refines the trajectories; fusion_server export writes them as NGSIM and
#     highD files (ngsim/, highd/) with car-following pairs;
#  4. the stages are evaluated against the ground truth: detection per agent
#     (edge_agent detect-eval), fused tracks and refined tracks (fusion_server eval);
#  5. fusion_server batch processes the DDS recording offline (compared with the
#     live table) and each agent's raw sensor recordings alone (coverage gain).
# --live: the deployed path instead of the replay: cooptraj-sim --live streams the drive over UDP on
# loopback at real time (and writes the same recordings), the agents read live UDP (LiDAR, GNSS/INS)
# and CAN (cannelloni) with the ports from the simulator's manifest, and the server runs on its own clock
# (run.clock: live).
# Usage: deploy/demo/run-demo.sh <build_dir> [--scenario NAME] [--speed X] [--duration S] [--seed N] [--out DIR] [--domain N]
#        [--scenario NAME]  a cooptraj-sim scenario (default: default, the freeway; urban: the Karlsruhe road
#                         network; the default --out folders get _NAME appended); the map frame and the RSU's
#                         surveyed pose of every stage come from the simulator's manifest
#        [--server-set key=value]...   (fusion_server overrides, e.g. engine.tracker.max_distance_m=4)
#        [--robustness]   faults in the live run: CAV1 0.5 m / 1 deg pose noise, RSU +100 ms latency,
#                         CAV2 killed for 10 s a third into the drive (default --out out/demo_robustness)
#        [--live]         live sensors, live agents, live-clock server (default --out out/demo_live)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${1:?usage: run-demo.sh <build_dir> [--speed X] [--duration S] [--seed N] [--out DIR] [--domain N] [--viz-port P]}"
shift
SPEED=1.0
DURATION=60
SEED=1
SCENARIO=default
OUT="$ROOT/out/demo"
DOMAIN="${COOPTRAJ_DEMO_DOMAIN:-42}"
SERVER_SET=()
VIZ_PORT="${COOPTRAJ_DEMO_VIZ_PORT:-8765}"
ROBUSTNESS=0
LIVE=0
OUT_GIVEN=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --speed) SPEED="$2"; shift 2 ;;
    --duration) DURATION="$2"; shift 2 ;;
    --seed) SEED="$2"; shift 2 ;;
    --scenario) SCENARIO="$2"; shift 2 ;;
    --out) OUT="$2"; OUT_GIVEN=1; shift 2 ;;
    --robustness) ROBUSTNESS=1; shift ;;
    --live) LIVE=1; shift ;;
    --domain) DOMAIN="$2"; shift 2 ;;
    --server-set) SERVER_SET+=(--set "$2"); shift 2 ;;
    --viz-port) VIZ_PORT="$2"; shift 2 ;;
    *) echo "run-demo: unknown option $1" >&2; exit 2 ;;
  esac
done
BIN="$BUILD_DIR/bin"
# Default output folders: out/demo, out/demo_robustness, out/demo_live; another scenario's get its name appended.
SUFFIX=""
if [[ $SCENARIO != default ]]; then SUFFIX="_$SCENARIO"; fi
if [[ $OUT_GIVEN -eq 0 ]]; then OUT="$ROOT/out/demo$SUFFIX"; fi
if [[ $ROBUSTNESS -eq 1 && $OUT_GIVEN -eq 0 ]]; then OUT="$ROOT/out/demo_robustness$SUFFIX"; fi
if [[ $LIVE -eq 1 && $OUT_GIVEN -eq 0 ]]; then OUT="$ROOT/out/demo_live$SUFFIX"; fi
if [[ $LIVE -eq 1 && ($ROBUSTNESS -eq 1 || $(awk -v s="$SPEED" 'BEGIN { print (s != 1) }') -eq 1) ]]; then
  echo "run-demo: --live runs at real time, without --robustness" >&2
  exit 2
fi
CONFIG="$ROOT/deploy/config"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
SIM="$OUT/sim"
LOGS="$OUT/logs"
EVAL="$OUT/eval"
mkdir -p "$LOGS" "$EVAL"
t_start=$(date +%s)
elapsed() { echo "$(($(date +%s) - t_start)) s"; }

# 1. The simulated drive (kept when the same scenario, seed and duration were
# simulated before by the simulator built now: a rebuilt one simulates anew).
if [[ $LIVE -eq 1 ]]; then
  : # simulated while it streams, below
elif [[ -f "$SIM/manifest.yaml" ]] && grep -q "^seed: $SEED\$" "$SIM/manifest.yaml" &&
  grep -q "^scenario: $SCENARIO\$" "$SIM/manifest.yaml" &&
  grep -q "^duration_s: $DURATION\$" "$SIM/manifest.yaml" && [[ "$SIM/manifest.yaml" -nt "$BIN/cooptraj-sim" ]]; then
  echo "demo: reusing the simulated drive in $SIM ($SCENARIO, seed $SEED, $DURATION s)"
else
  echo "demo: simulating $DURATION s of the $SCENARIO scenario (seed $SEED) ..."
  rm -rf "$SIM"
  "$BIN/cooptraj-sim" --scenario "$SCENARIO" --duration "$DURATION" --seed "$SEED" --out "$SIM" --quiet \
    >"$LOGS/sim.log" 2>&1 || { cat "$LOGS/sim.log" >&2; exit 1; }
  sed 's/^/  /' "$LOGS/sim.log"
fi

# 2. The platform over DDS.
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT INT TERM
rm -f "$OUT"/tracks*.csv "$OUT"/tracks*.jsonl "$OUT"/detections*.csv "$OUT/summary.json"
if [[ $LIVE -eq 1 ]]; then MODE="live UDP sensors, live clock"; else MODE="replay x$SPEED"; fi
echo "demo: fusion_server + cav1, rsu (Fast DDS) + cav2 (Cyclone DDS) on loopback domain $DOMAIN, $MODE [$(elapsed)]"
# The DDS traffic of the run, recorded as a rosbag2 sqlite3 bag (cooptraj-bag info "$OUT/bag"); started
# first, so that it has matched every writer before the agents' first frame (the topics are volatile).
rm -rf "$OUT/bag"
"$BIN/cooptraj-bag" record -o "$OUT/bag" --domain "$DOMAIN" --profile-file "$ROOT/deploy/dds/fastdds_profiles.xml" \
  --fastdds-profile cooptraj_participant_loopback >"$LOGS/bag.log" 2>&1 &
recorder=$!
LIVE_SET=()
if [[ $LIVE -eq 1 ]]; then
  # The simulator writes its manifest (ports, INS columns) and map at once and starts the drive 6 s
  # later, at whatever sub-second instant it was launched (DDS discovery of every participant).
  echo "demo: cooptraj-sim --live: $DURATION s of the $SCENARIO scenario (seed $SEED) over UDP on loopback [$(elapsed)]"
  rm -rf "$SIM"
  "$BIN/cooptraj-sim" --scenario "$SCENARIO" --duration "$DURATION" --seed "$SEED" --out "$SIM" --quiet \
    --live --live-delay 6 >"$LOGS/sim.log" 2>&1 &
  sim_pid=$!
  pids+=("$sim_pid")
  for _ in $(seq 100); do [[ -f "$SIM/manifest.yaml" && -f "$SIM/map.osm" ]] && break; sleep 0.1; done
  [[ -f "$SIM/manifest.yaml" ]] || { cat "$LOGS/sim.log" >&2; echo "demo: no manifest from cooptraj-sim" >&2; exit 1; }
  LIVE_SET=(--set run.clock=live)
fi
# The simulator's map frame and the RSU's surveyed pose, for every stage (the sim_*.yaml configs hold the
# default scenario's).
mapfile -t MANIFEST < <("$ROOT/deploy/demo/manifest_frame.py" "$SIM/manifest.yaml")
FRAME_SET=(--set "map_frame.origin.latitude_deg=${MANIFEST[0]}" --set "map_frame.origin.longitude_deg=${MANIFEST[1]}"
  --set "map_frame.origin.altitude_m=${MANIFEST[2]}")
RSU_SET=(--set "fixed_pose.latitude_deg=${MANIFEST[3]}" --set "fixed_pose.longitude_deg=${MANIFEST[4]}"
  --set "fixed_pose.altitude_m=${MANIFEST[5]}" --set "fixed_pose.yaw_deg=${MANIFEST[6]}")
ORIGIN=(--frame local_enu --origin-lat "${MANIFEST[0]}" --origin-lon "${MANIFEST[1]}" --origin-alt "${MANIFEST[2]}")
# The same as batch --agent-set overrides: the frame for every agent (AGENT_SET), the pose for the RSU
# (with all three agents: RSU_AGENT_SET; the RSU alone: RSU_ALONE_SET).
AGENT_SET=() RSU_AGENT_SET=() RSU_ALONE_SET=()
for ((i = 1; i < ${#FRAME_SET[@]}; i += 2)); do AGENT_SET+=(--agent-set "${FRAME_SET[i]}"); done
for ((i = 1; i < ${#RSU_SET[@]}; i += 2)); do
  RSU_AGENT_SET+=(--agent-set "rsu:${RSU_SET[i]}")
  RSU_ALONE_SET+=(--agent-set "${RSU_SET[i]}")
done
"$BIN/fusion_server" run -c "$CONFIG/sim_server.yaml" --set "dds.domain_id=$DOMAIN" --set "output.directory=$OUT" \
  --set "world.map=$SIM/map.osm" --set "viz.port=$VIZ_PORT" "${FRAME_SET[@]}" "${LIVE_SET[@]}" "${SERVER_SET[@]}" \
  >"$LOGS/fusion_server.log" 2>&1 &
server=$!
pids+=("$server")
if [[ $VIZ_PORT != 0 ]]; then
  echo "demo: live view on http://127.0.0.1:$VIZ_PORT/ (Foxglove Studio: Open connection, Foxglove WebSocket, ws://127.0.0.1:$VIZ_PORT)"
fi
# Loopback-only DDS profiles (nothing leaves this machine); CAV2 speaks Cyclone DDS to show interop.
FASTDDS_LOOPBACK=(--set "dds.vendor=fastdds" --set "dds.config_file=$ROOT/deploy/dds/fastdds_profiles.xml"
  --set "dds.fastdds_participant_profile=cooptraj_participant_loopback")
CYCLONE_LOOPBACK=(--set "dds.vendor=cyclonedds" --set "dds.config_file=$ROOT/deploy/dds/cyclonedds_loopback.xml")
# One timeline for the three agents (an agent restarted mid-drive rejoins it in step).
START_AT=$(($(date +%s%N) + 5000000000))  # 5 s: DDS discovery of every participant on loopback
declare -A FAULTS=()
if [[ $ROBUSTNESS -eq 1 ]]; then
  FAULTS[cav1]="--set fault.pose_noise_m=0.5 --set fault.pose_noise_deg=1.0"
  FAULTS[rsu]="--set fault.extra_latency=100ms"
fi
# --live: each agent's live inputs, on the ports of the simulator's manifest.
live_inputs() {  # agent
  /usr/bin/python3 - "$SIM/manifest.yaml" "$1" <<'PY'
import sys, yaml
manifest = yaml.safe_load(open(sys.argv[1]))
agent = next(a for a in manifest["agents"] if a["id"] == sys.argv[2])
sets = [f"lidar.input=udp", f"lidar.port={agent['lidar']['udp_port']}"]
if agent["kind"] != "rsu":  # the RSU uses its surveyed pose
    sets += ["gnss.input=udp", f"gnss.port={agent['gnss']['udp_port']}"]
    if "header" in agent["gnss"]:  # INS CSV rows: the columns, should the header line go by unseen
        sets.append(f"gnss.ins_header={agent['gnss']['header']}")
if agent.get("can", {}).get("udp_port"):  # CAN frames as cannelloni datagrams
    sets += ["can.input=udp", f"can.port={agent['can']['udp_port']}"]
print("\n".join(f"--set\n{s}" for s in sets))
PY
}
start_agent() {  # agent [extra args...]
  local agent="$1"; shift
  local dds inputs=() pose=()
  if [[ $agent == cav2 ]]; then dds=("${CYCLONE_LOOPBACK[@]}"); else dds=("${FASTDDS_LOOPBACK[@]}"); fi
  if [[ $agent == rsu ]]; then pose=("${RSU_SET[@]}"); fi
  if [[ $LIVE -eq 1 ]]; then
    mapfile -t inputs < <(live_inputs "$agent")
  else
    inputs=(--set "source.speed=$SPEED" --set "source.data_dir=$SIM" --set "source.start_at_ns=$START_AT")
  fi
  # shellcheck disable=SC2086
  "$BIN/edge_agent" run -c "$CONFIG/sim_$agent.yaml" "${dds[@]}" --set "dds.domain_id=$DOMAIN" \
    "${FRAME_SET[@]}" "${pose[@]}" "${inputs[@]}" ${FAULTS[$agent]:-} "$@" >>"$LOGS/$agent.log" 2>&1 &
}
rm -f "$LOGS"/cav1.log "$LOGS"/cav2.log "$LOGS"/rsu.log
for agent in cav1 cav2 rsu; do
  start_agent "$agent"
  pids+=("$!")
  if [[ $agent == cav2 ]]; then cav2_pid=$!; fi
done
status=0
# A screenshot of the live view half-way through the drive (headless Chromium over WebDriver, when installed).
rm -f "$OUT/live_view.png"
if [[ $VIZ_PORT != 0 ]] && command -v chromium >/dev/null && command -v chromedriver >/dev/null; then
  ( sleep "$(awk -v d="$DURATION" -v s="$SPEED" 'BEGIN { printf "%.3f", 5 + d / 2 / s }')"
    python3 "$ROOT/deploy/demo/live_view_screenshot.py" "http://127.0.0.1:$VIZ_PORT/" "$OUT/live_view.png" \
      --min-tracks 3 >"$LOGS/live_view.log" 2>&1 ||
      echo "demo: the live-view screenshot failed (see $LOGS/live_view.log)" >&2 ) &
fi
if [[ $ROBUSTNESS -eq 1 ]]; then
  # CAV2 dies a third into the drive and comes back 10 s (of drive time) later, in step.
  kill_after=$(awk -v d="$DURATION" -v s="$SPEED" 'BEGIN { printf "%.3f", 5 + d / 3 / s }')
  back_after=$(awk -v s="$SPEED" 'BEGIN { printf "%.3f", 10 / s }')
  skip_s=$(awk -v d="$DURATION" 'BEGIN { printf "%.3f", d / 3 + 10 }')
  sleep "$kill_after"
  echo "demo: robustness: killing cav2 (SIGKILL) for 10 s of drive time [$(elapsed)]"
  kill -KILL "$cav2_pid" 2>/dev/null || true
  wait "$cav2_pid" 2>/dev/null || true
  sleep "$back_after"
  echo "demo: robustness: cav2 restarts ${skip_s} s into its recording [$(elapsed)]"
  start_agent cav2 --set "source.skip=${skip_s}s" --set wait_for_subscribers=0s
  new_pids=()
  for p in "${pids[@]}"; do [[ $p == "$cav2_pid" ]] || new_pids+=("$p"); done
  pids=("${new_pids[@]}" "$!")
fi
if [[ $LIVE -eq 1 ]]; then
  # Live agents run until stopped: once the simulator has sent the whole drive, stop them; the server
  # stops when every agent is gone (run.exit_when_idle).
  wait "$sim_pid" || status=$?
  sed 's/^/  /' "$LOGS/sim.log"
  sleep 1
  for p in "${pids[@]}"; do [[ $p == "$server" || $p == "$sim_pid" ]] || kill -INT "$p" 2>/dev/null || true; done
fi
for p in "${pids[@]}"; do [[ $p == "$server" || ($LIVE -eq 1 && $p == "$sim_pid") ]] || wait "$p" || status=$?; done
wait "$server" || status=$?
pids=()
kill -INT "$recorder" 2>/dev/null || true
wait "$recorder" || echo "demo: the recorder failed (see $LOGS/bag.log)" >&2
if [[ $status -ne 0 ]]; then
  echo "demo: a process failed (exit $status); logs in $LOGS" >&2
  tail -n 5 "$LOGS"/*.log >&2
  exit "$status"
fi
tail -n 3 "$LOGS/fusion_server.log" | sed 's/^.*\] /  /'

# 3. Post-processing.
echo "demo: post-processing the trajectories [$(elapsed)]"
"$BIN/fusion_server" postprocess --in "$OUT/tracks.csv" --out "$OUT/tracks_refined.csv" --map "$SIM/map.osm" \
  "${ORIGIN[@]}" --report "$EVAL/postprocess.json" \
  >"$LOGS/postprocess.log" 2>&1 ||
  { cat "$LOGS/postprocess.log" >&2; exit 1; }

# Car-following datasets of the refined table: NGSIM (feet) and highD, lanes from the map.
for format in ngsim highd; do
  "$BIN/fusion_server" export --format "$format" --in "$OUT/tracks_refined.csv" --out "$OUT/$format" --map "$SIM/map.osm" \
    "${ORIGIN[@]}" >>"$LOGS/export.log" 2>&1 ||
    { cat "$LOGS/export.log" >&2; exit 1; }
done

# 4. Evaluation against the ground truth.
echo "demo: evaluating against the ground truth [$(elapsed)]"
for agent in cav1 cav2 rsu; do
  "$BIN/edge_agent" detect --input "$SIM/$agent/lidar.pcap" --time-source sensor --config "$CONFIG/sim_$agent.yaml" \
    --config-section detection --out "$EVAL/detections_$agent.csv" \
    >"$LOGS/detect_$agent.log" 2>&1
  "$BIN/edge_agent" detect-eval --sim "$SIM" --agent "$agent" --detections "$EVAL/detections_$agent.csv" \
    --json "$EVAL/detection_$agent.json" >"$EVAL/detection_$agent.txt"
done
# With the map: turn movements per approach, the tracks' against the truth's.
TURNS=(--map "$SIM/map.osm" "${ORIGIN[@]}")
"$BIN/fusion_server" eval --truth "$SIM/truth_vehicles.csv" --min-points 20 --classes vehicles --tracks "$OUT/tracks.csv" --out "$EVAL/fused.json" \
  "${TURNS[@]}" >"$EVAL/fused.txt" 2>&1
"$BIN/fusion_server" eval --truth "$SIM/truth_vehicles.csv" --min-points 20 --classes vehicles --tracks "$OUT/tracks_refined.csv" \
  --out "$EVAL/refined.json" "${TURNS[@]}" >"$EVAL/refined.txt" 2>&1

# 5. Offline: the DDS recording through the batch mode (compared with the live table), and each
#    agent's raw sensor recordings alone (what one agent covers without cooperation).
echo "demo: offline batch of the recording, and single-agent batches [$(elapsed)]"
BATCH=(-c "$CONFIG/sim_server.yaml" --set "world.map=$SIM/map.osm" "${FRAME_SET[@]}" "${SERVER_SET[@]}")
rm -rf "$OUT/offline" "$OUT/single"
"$BIN/fusion_server" batch "${BATCH[@]}" --set "output.directory=$OUT/offline" --bag "$OUT/bag" \
  >"$LOGS/offline.log" 2>&1 || { cat "$LOGS/offline.log" >&2; exit 1; }
"$BIN/fusion_server" compare "$OUT/tracks.csv" "$OUT/offline/tracks.csv" --json "$EVAL/offline_vs_live.json" \
  >"$EVAL/offline_vs_live.txt"
"$BIN/fusion_server" eval --truth "$SIM/truth_vehicles.csv" --min-points 20 --classes vehicles --tracks "$OUT/offline/tracks.csv" \
  --out "$EVAL/offline.json" >"$EVAL/offline.txt" 2>&1
for agent in cav1 cav2 rsu; do
  # shellcheck disable=SC2086
  "$BIN/fusion_server" batch "${BATCH[@]}" --set "output.directory=$OUT/single/$agent" \
    --agent "$CONFIG/sim_$agent.yaml" --agent-set "source.data_dir=$SIM" "${AGENT_SET[@]}" \
    $(if [[ $agent == rsu ]]; then printf '%s\n' "${RSU_ALONE_SET[@]}"; fi) \
    $(if [[ $ROBUSTNESS -eq 1 ]]; then echo "${FAULTS[$agent]:-}" | sed 's/--set/--agent-set/g'; fi) \
    >"$LOGS/single_$agent.log" 2>&1 || { cat "$LOGS/single_$agent.log" >&2; exit 1; }
  "$BIN/fusion_server" eval --truth "$SIM/truth_vehicles.csv" --min-points 20 --classes vehicles --tracks "$OUT/single/$agent/tracks.csv" \
    --out "$EVAL/single_$agent.json" >"$EVAL/single_$agent.txt" 2>&1
done
if [[ $LIVE -eq 1 ]]; then
  # The replay of the same drive, for comparison: the simulator's recordings of what it streamed, through
  # the three agents and the server in the batch mode (equal to a replay demo's table), and post-processed.
  rm -rf "$OUT/replay"
  "$BIN/fusion_server" batch "${BATCH[@]}" --set "output.directory=$OUT/replay" \
    --agent "$CONFIG/sim_cav1.yaml" --agent "$CONFIG/sim_cav2.yaml" --agent "$CONFIG/sim_rsu.yaml" \
    --agent-set "source.data_dir=$SIM" "${AGENT_SET[@]}" "${RSU_AGENT_SET[@]}" >"$LOGS/replay.log" 2>&1 || { cat "$LOGS/replay.log" >&2; exit 1; }
  "$BIN/fusion_server" postprocess --in "$OUT/replay/tracks.csv" --out "$OUT/replay/tracks_refined.csv" \
    --map "$SIM/map.osm" "${ORIGIN[@]}" \
    >>"$LOGS/replay.log" 2>&1 || { cat "$LOGS/replay.log" >&2; exit 1; }
  for stage in tracks tracks_refined; do
    "$BIN/fusion_server" eval --truth "$SIM/truth_vehicles.csv" --min-points 20 --classes vehicles --tracks "$OUT/replay/$stage.csv" \
      --out "$EVAL/replay_$stage.json" >"$EVAL/replay_$stage.txt" 2>&1
  done
fi

python3 - "$EVAL" "$ROBUSTNESS" "$LIVE" "$OUT/summary.json" <<'PY'
import json, sys, os, re
d = sys.argv[1]
robustness = sys.argv[2] == "1"
live = sys.argv[3] == "1"
print("\nstage                      recall  precision  MOTA    IDsw  pos RMSE [m]")
for agent in ("cav1", "cav2", "rsu"):
    m = json.load(open(os.path.join(d, f"detection_{agent}.json")))["overall"]
    print(f"detection {agent:<6} 0-60 m    {m['recall']:.3f}   {m['precision']:.3f}      -       -     "
          f"{m['median_centre_error_m']:.3f} (median centre)")
for stage, name in (("fused", "fused tracks"), ("refined", "post-processed")):
    m = json.load(open(os.path.join(d, f"{stage}.json")))
    mota = m["MOTA"] if m["MOTA"] is not None else float("nan")
    print(f"{name:<26} {m['recall']:.3f}   {m['precision']:.3f}      {mota:.3f}  {m['id_switches']:>4}  "
          f"{m['errors']['position_rmse_m']:.3f}")
for stage, name in (("fused", "people, fused"), ("refined", "people, post-processed")):
    # Pedestrians and cyclists (the urban scenario's; a truth without them has no such group).
    g = json.load(open(os.path.join(d, f"{stage}.json"))).get("class_groups", {}).get("persons")
    if g and g["GT"] > 0:
        print(f"{name:<26} {g['recall']:.3f}   {g['precision']:.3f}      {g['MOTA']:.3f}  {g['id_switches']:>4}  "
              f"{g['errors']['position_rmse_m']:.3f}")
for stage, name in (("fused", "fused tracks"), ("refined", "post-processed")):
    t = json.load(open(os.path.join(d, f"{stage}.json"))).get("turn_movements")
    if t and t["truth_passages"] > 0:
        print(f"turn movements, {name:<15} {t['counted']} of {t['truth_passages']} observable junction passages counted "
              f"in their approach and turn ({100 * t['accuracy']:.1f} %), {t['overcounted']} too many")
print("\nwithout cooperation (one agent's recordings through the batch mode, same ground truth):")
best = None
for agent in ("cav1", "cav2", "rsu"):
    m = json.load(open(os.path.join(d, f"single_{agent}.json")))
    mota = m["MOTA"] if m["MOTA"] is not None else float("nan")
    best = mota if best is None else max(best, mota)
    print(f"{agent + ' alone':<26} {m['recall']:.3f}   {m['precision']:.3f}      {mota:.3f}  {m['id_switches']:>4}  "
          f"{m['errors']['position_rmse_m']:.3f}")
c = json.load(open(os.path.join(d, "offline_vs_live.json")))
o = json.load(open(os.path.join(d, "offline.json")))
print(f"\noffline batch of the DDS recording vs the live table: {100 * c['fraction_a_paired']:.1f} % of the live rows and "
      f"{100 * c['fraction_b_paired']:.1f} % of the offline rows paired within {c['max_distance_m']:.1f} m, median "
      f"difference {c['position_diff_p50_m']:.3f} m; offline MOTA {o['MOTA']:.3f}")
if live:
    summary = json.load(open(sys.argv[4]))
    rows = {}
    for stage, replay in (("fused", "replay_tracks"), ("refined", "replay_tracks_refined")):
        a = json.load(open(os.path.join(d, f"{stage}.json")))
        b = json.load(open(os.path.join(d, f"{replay}.json")))
        rows[stage] = {"live_mota": a["MOTA"], "replay_mota": b["MOTA"], "live_rmse_m": a["errors"]["position_rmse_m"],
                       "replay_rmse_m": b["errors"]["position_rmse_m"], "live_id_switches": a["id_switches"],
                       "replay_id_switches": b["id_switches"]}
    rows["frames_rejected"] = summary.get("frames_rejected_by_reason", {})
    rows["agents"] = {k: {f: v.get(f) for f in ("frames_received", "frames_used", "state", "clock_offset_ms",
                                                "clock_offset_source", "latency_ms", "receive_delay_ms")}
                      for k, v in summary.get("agents", {}).items()}
    for agent in rows["agents"]:  # what the agents took from their live CAN (their log's last "can:" line)
        log = os.path.join(os.path.dirname(d), "logs", f"{agent}.log")
        found = re.findall(r"can: (\d+) frames, (\d+) rejected, (\d+) bad, (\d+) lost datagrams; (\d+) vehicle states",
                           open(log).read()) if os.path.exists(log) else []
        if found:
            frames, rejected, bad, lost, states = map(int, found[-1])
            rows["agents"][agent]["can"] = {"frames": frames, "rejected": rejected, "bad": bad,
                                            "lost_datagrams": lost, "vehicle_states": states}
    json.dump(rows, open(os.path.join(d, "live_vs_replay.json"), "w"), indent=1)
    print("\nthe same drive replayed (the simulator's recordings of what it streamed, through the batch mode):")
    for stage, name in (("fused", "fused"), ("refined", "post-processed")):
        r = rows[stage]
        print(f"  {name:<15} live MOTA {r['live_mota']:.3f} / {r['live_id_switches']} IDsw / RMSE {r['live_rmse_m']:.3f} m,"
              f" replay {r['replay_mota']:.3f} / {r['replay_id_switches']} / {r['replay_rmse_m']:.3f} m: difference "
              f"{r['live_mota'] - r['replay_mota']:+.3f} MOTA, {r['live_rmse_m'] - r['replay_rmse_m']:+.3f} m")
    rejected = ", ".join(f"{k} {v}" for k, v in rows["frames_rejected"].items()) or "none"
    clocks = ", ".join(f"{k} {v['clock_offset_ms']:+.2f} ms ({v['clock_offset_source']}), latency {v['latency_ms']:.1f} ms"
                       for k, v in rows["agents"].items()
                       if v.get("clock_offset_ms") is not None and v.get("latency_ms") is not None)
    print(f"  frames rejected by the live server: {rejected}; agent clocks vs GNSS: {clocks}")
    can = ", ".join(f"{k} {v['can']['frames']} frames ({v['can']['lost_datagrams']} datagrams lost) -> "
                    f"{v['can']['vehicle_states']} vehicle states" for k, v in rows["agents"].items() if "can" in v)
    print(f"  live CAN: {can or 'none'}")
if robustness:
    fused = json.load(open(os.path.join(d, "fused.json")))["MOTA"]
    verdict = "holds" if fused >= best else "FAILS"
    print(f"robustness: fused MOTA {fused:.3f} vs best single agent {best:.3f}: the bar (fused >= best single) {verdict}")
PY
# The report: report-data computes what it shows (eval's matching, the map's layers, the repair
# example with post-processing's predictions); make_report.py only draws (Debian's matplotlib, hence
# /usr/bin/python3 in its first line).
{ "$BIN/fusion_server" report-data "$OUT" && "$ROOT/tools/report/make_report.py" "$OUT"; } >"$LOGS/report.log" 2>&1 ||
  { cat "$LOGS/report.log" >&2; exit 1; }
echo
echo "demo: done in $(elapsed): report $OUT/report.html; output in $OUT (tracks.csv / tracks.jsonl = the paper's table, tracks_refined.csv,"
echo "      ngsim/, highd/ = the refined table as NGSIM and highD files, summary.json, bag/ = the DDS recording,"
echo "      sim/ = simulated drive + ground truth, eval/ = metrics, logs/)"
