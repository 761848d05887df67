#!/usr/bin/env bash
# The deployed fusion_server daemon links only what it runs: no PCL, OpenCV or
# ROS 1 library among the shared libraries the loader resolves for it (ldd).
# Usage: check_daemon_libraries.sh PATH/TO/fusion_server
set -euo pipefail
binary="$1"
[[ -x "$binary" ]] || { echo "check_daemon_libraries: $binary is not an executable" >&2; exit 1; }
libs="$(ldd "$binary")"
count="$(grep -c '=>' <<<"$libs" || true)"
forbidden="$(grep -E 'lib(pcl_|opencv_|rosbag|roscpp|rosconsole|roslz4|rostime|cpp_common|onnx)' <<<"$libs" || true)"
if [[ -n "$forbidden" ]]; then
  echo "check_daemon_libraries: $binary links libraries the daemon does not run:" >&2
  echo "$forbidden" >&2
  exit 1
fi
# The check must see a real dependency list: the DDS vendors are always there.
grep -q 'libfastrtps' <<<"$libs" || { echo "check_daemon_libraries: no libfastrtps in ldd $binary: the check saw nothing" >&2; exit 1; }
echo "check_daemon_libraries: $binary: $count shared libraries, none of PCL, OpenCV or ROS 1"
