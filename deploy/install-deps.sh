#!/usr/bin/env bash
# Installs every Debian package CoopTraj needs to build, test and run.
# Idempotent: when everything is present it only checks (dpkg-query) and exits;
# `apt-get update` runs only when something is missing.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # DDS: Fast DDS (C++ API + code generator) and Cyclone DDS (C API + idlc)
  libfastrtps-dev libfastcdr-dev fastddsgen
  cyclonedds-dev cyclonedds-tools
  # maths, geometry, perception
  libeigen3-dev libpcl-dev libopencv-dev libgeographiclib-dev libboost-math-dev libboost-dev
  # configuration, logging, CLI, formats
  libyaml-cpp-dev nlohmann-json3-dev libspdlog-dev libfmt-dev libcli11-dev
  libsqlite3-dev libpugixml-dev
  # OpenDRIVE geoReference projections
  libproj-dev
  # systemd service notifications (Type=notify, watchdog) of the daemons
  libsystemd-dev
  # the daemons' /healthz and /metrics endpoint (HTTP server)
  libcpp-httplib-dev
  # the live view: Foxglove WebSocket server (header-only)
  libwebsocketpp-dev
  # browser tests of the live view page (headless)
  chromium chromium-driver
  # ROS 1 bag reading (rosbag_storage + sensor_msgs; the chunk checks decompress with libbz2 and
  # roslz4 themselves), and python3-rosbag for tests that write bags
  librosbag-storage-dev libsensor-msgs-dev libbz2-dev libroslz4-dev python3-rosbag
  # fuzzing: clang with libFuzzer
  clang libclang-rt-14-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  # cnn_seg tests: write small ONNX models with the ONNX protobuf classes (onnx_proto)
  libonnx-dev libprotobuf-dev
  # the bag tests' independent sqlite3 check (standard library only); the demo's HTML report
  # (tools/report: matplotlib draws, PyYAML reads the simulator's manifest)
  python3 python3-matplotlib python3-yaml
)

# One dpkg-query for all packages; a package it does not know prints nothing.
declare -A installed=()
while read -r pkg status; do
  [[ "$status" == ii* ]] && installed["$pkg"]=1
done < <(dpkg-query -W -f='${Package} ${db:Status-Abbrev}\n' "${PACKAGES[@]}" 2>/dev/null || true)
missing=()
for pkg in "${PACKAGES[@]}"; do
  [[ -n "${installed[$pkg]:-}" ]] || missing+=("$pkg")
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "install-deps: installing ${#missing[@]} missing package(s): ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
