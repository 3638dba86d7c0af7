#!/usr/bin/env bash
# The controller stands alone: builds diffbot_msgs and diffbot_control (with diffbot_testing, the
# header-only kit its rostests share) in a workspace of their own (no diffbot_sim, no diffbot_bringup), in an environment that sees no other workspace, runs the
# controller's gtests there and the node's rostest against its fake world (the node runs without
# the simulator). Writes JUnit results for tools/run_tests.sh:
#   tools/standalone_controller.sh <results dir> <workspace dir>
#   tools/standalone_controller.sh --list      the result files it writes, one per line
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="/usr/bin:/bin:$PATH"
gtests=(test_planar test_posture_law test_defaults)  # the gtests of the two packages (no master)
if [ "${1:-}" = --list ]; then
  echo "standalone/build.xml"
  for t in "${gtests[@]}"; do echo "standalone/$t.xml"; done
  echo "standalone/node.xml"
  exit 0
fi
results="$1"
ws="$2"
out="$results/standalone"
mkdir -p "$out"
rm -rf "$ws"
mkdir -p "$ws"
junit() { /usr/bin/python3 "$root/tools/junit.py" "$out/$1" "standalone" "$2" "$3" "$4" "$5" "$6" ""; }

# A clean environment: only the system's ROS (Debian installs it in /usr), none of our other
# workspaces on CMAKE_PREFIX_PATH or ROS_PACKAGE_PATH, so a hidden dependency would fail the build.
# The run's network settings (tools/private_ros.sh) are kept: only those that are set (roscpp
# refuses an empty ROS_HOSTNAME).
clean_env=(env -i HOME="$HOME" PATH="$PATH" LANG=C.UTF-8)
for var in ROS_MASTER_URI ROS_IP ROS_HOSTNAME DIFFBOT_PRIVATE_ROS; do
  [ -z "${!var:-}" ] || clean_env+=("$var=${!var}")
done
start=$SECONDS
if "${clean_env[@]}" SKIP_INSTALL=1 DIFFBOT_WS="$ws" DIFFBOT_PACKAGES="diffbot_msgs diffbot_testing diffbot_control" \
  "$root/tools/setup.sh" >"$ws/setup.log" 2>&1 &&
  "${clean_env[@]}" bash -c "source '$ws/devel/setup.bash' && make -C '$ws/build' -j$(nproc) tests" \
    >"$ws/tests_build.log" 2>&1; then
  present="$(find "$ws/src" -mindepth 1 -maxdepth 1 -xtype d -printf '%f\n' | sort | paste -sd ' ' -)"
  if [ "$present" != "diffbot_control diffbot_msgs diffbot_testing" ] ||
    [ -e "$ws/devel/share/diffbot_sim" ]; then
    junit build.xml build failed "$((SECONDS - start))" "the workspace holds more than diffbot_msgs, diffbot_testing and diffbot_control: $present" ""
  else
    junit build.xml build passed "$((SECONDS - start))" "" ""
  fi
else
  cat "$ws/tests_build.log" >>"$ws/setup.log" 2>/dev/null
  junit build.xml build failed "$((SECONDS - start))" \
    "diffbot_msgs + diffbot_testing + diffbot_control alone do not build (log: $ws/setup.log)" "$ws/setup.log"
fi

for t in "${gtests[@]}"; do
  exe="$(find "$ws/devel/lib" -type f -name "$t" 2>/dev/null | head -n 1)"
  if [ -z "$exe" ]; then
    junit "$t.xml" "$t" failed 0 "$t was not built in the standalone workspace" "$ws/setup.log"
    continue
  fi
  "${clean_env[@]}" bash -c "source '$ws/devel/setup.bash' && '$exe' --gtest_output=xml:'$out/$t.xml'" \
    >"$ws/$t.log" 2>&1
  [ -s "$out/$t.xml" ] || junit "$t.xml" "$t" failed 0 "$t wrote no result" "$ws/$t.log"
done

# The node in that workspace: its rostest (fake clock and odometry, no simulator); its cases are
# counted as the test node wrote them.
start=$SECONDS
node_results="$ws/test_results"
"${clean_env[@]}" ROS_TEST_RESULTS_DIR="$node_results" bash -c \
  "source '$ws/devel/setup.bash' && rostest diffbot_control posture_controller_node.test" >"$ws/node.log" 2>&1
node_xml="$node_results/diffbot_control/rosunit-posture_controller_node.xml"
if [ -s "$node_xml" ] && grep -q '<testsuite[^>]* tests="[1-9]' "$node_xml"; then
  cp "$node_xml" "$out/node.xml"
else
  junit node.xml posture_controller_node_rostest failed "$((SECONDS - start))" \
    "posture_controller_node.test in the standalone workspace wrote no results (log: $ws/node.log)" "$ws/node.log"
fi
