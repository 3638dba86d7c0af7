#!/usr/bin/env bash
# Benchmarks: Google Benchmark of the model library, and the simulator node's wall time per
# simulated second at realtime_factor 0 (as fast as it can). Results: results/bench_model.json.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# ROS 1 on Debian is Python 3 of /usr/bin; a python3 earlier on PATH (pyenv, venv) lacks rospy,
# and ROS tools started with "#!/usr/bin/env python3" (rostopic, hztest, ...) would pick it.
export PATH="/usr/bin:/bin:$PATH"
ws="${DIFFBOT_WS:-$root/build/ws}"
out="${BENCH_RESULTS:-$root/results}"
mkdir -p "$out"
# shellcheck disable=SC1091
set +u; source "$ws/devel/setup.bash"; set -u
bench="$ws/devel/lib/diffbot_sim/bench_diff_drive_model"
[ -x "$bench" ] || { echo "bench: $bench not built (CATKIN_ENABLE_TESTING=ON builds it)"; exit 1; }
taskset -c 0 "$bench" --benchmark_out="$out/bench_model.json" --benchmark_out_format=json ${BENCH_ARGS:-}
"$root/tools/sim_speed.sh"
