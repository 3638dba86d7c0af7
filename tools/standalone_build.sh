#!/usr/bin/env bash
# A package stands alone: builds it with only the packages it needs in a workspace of their own,
# in an environment that sees no other workspace (a hidden dependency fails the build), runs the
# gtests of those packages there and the package's rostests (each needs nothing beyond them).
# Writes JUnit results for tools/run_tests.sh into <results dir>/standalone_<check>/:
#   tools/standalone_build.sh <check> <results dir> <workspace dir>
#   tools/standalone_build.sh <check> --list   the result files it writes (relative to <results
#                                              dir>), one per line
#   tools/standalone_build.sh <check> --describe  what stands alone, with which packages (one line)
#   tools/standalone_build.sh --checks         the checks, one per line
# The checks (the packages of each, their gtests and rostests: check_definition below):
#   controller  diffbot_msgs + diffbot_testing + diffbot_control: no simulator, no robot
#               description; the node's rostest against its fake world
#   sim         diffbot_msgs + diffbot_description + diffbot_testing + diffbot_sim: no
#               controller; the simulator's rostests with the robot of diffbot_description
# diffbot_testing, the header-only kit (on diffbot_msgs only) that every package's tests share, is
# in both: their test code includes it (find_package(diffbot_testing REQUIRED) in their tests).
# Every master and node runs in a network namespace of its own (tools/private_ros.sh).
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="/usr/bin:/bin:$PATH"
checks=(controller sim)

# check_definition <check>: sets what (for run_tests.sh's line), packages, gtests (the gtests of
# those packages that need no master) and rostests (<package>/<launch file name without .test>,
# whose <test test-name> is that name too).
check_definition() {
  case "$1" in
    controller)
      what="controller alone"
      packages=(diffbot_msgs diffbot_testing diffbot_control)
      gtests=(test_planar test_yaml_params test_posture_law test_controller_core test_progress_monitor test_defaults)
      rostests=(diffbot_control/posture_controller_node)
      ;;
    sim)
      what="simulator alone"
      packages=(diffbot_msgs diffbot_description diffbot_testing diffbot_sim)
      gtests=(test_planar test_yaml_params description_urdf_test test_diff_drive_model test_diagnostic_names test_long_run)
      rostests=(diffbot_sim/sim_integration diffbot_sim/sim_conflict diffbot_sim/sim_drop_in
        diffbot_sim/sim_drop_in_no_tf)
      ;;
    *)
      echo "standalone_build.sh: no check '$1' (the checks: ${checks[*]})" >&2
      exit 2
      ;;
  esac
}

if [ "${1:-}" = --checks ]; then
  printf '%s\n' "${checks[@]}"
  exit 0
fi
usage() { sed -n '6,10p' "${BASH_SOURCE[0]}" >&2; exit 2; }
[ $# -ge 2 ] || usage
check="$1"
check_definition "$check"
suite="standalone_$check"
alone="$(printf '%s\n' "${packages[@]}" | paste -sd ' ' - | sed 's/ / + /g')"
if [ "$2" = --describe ]; then
  echo "$what ($alone)"
  exit 0
fi
if [ "$2" = --list ]; then
  echo "$suite/build.xml"
  for t in "${gtests[@]}"; do echo "$suite/$t.xml"; done
  for r in "${rostests[@]}"; do echo "$suite/${r#*/}.xml"; done
  exit 0
fi
[ $# -eq 3 ] || usage
# shellcheck source=private_ros.sh
source "$root/tools/private_ros.sh"
private_ros "$0" "$@"
# Absolute: the test nodes of the rostests write into ROS_TEST_RESULTS_DIR from a folder of their own.
results="$(realpath -m "$2")"
ws="$(realpath -m "$3")"
out="$results/$suite"
mkdir -p "$out"
rm -rf "$ws"
mkdir -p "$ws"
junit() { /usr/bin/python3 "$root/tools/junit.py" "$out/$1" "$suite" "$2" "$3" "$4" "$5" "$6" ""; }

# A clean environment: only the system's ROS (Debian installs it in /usr), none of our other
# workspaces on CMAKE_PREFIX_PATH or ROS_PACKAGE_PATH, so a hidden dependency would fail the build.
# The run's network settings (tools/private_ros.sh) are kept: only those that are set (roscpp
# refuses an empty ROS_HOSTNAME).
clean_env=(env -i HOME="$HOME" PATH="$PATH" LANG=C.UTF-8)
for var in ROS_MASTER_URI ROS_IP ROS_HOSTNAME DIFFBOT_PRIVATE_ROS; do
  [ -z "${!var:-}" ] || clean_env+=("$var=${!var}")
done
start=$SECONDS
if "${clean_env[@]}" SKIP_INSTALL=1 DIFFBOT_WS="$ws" DIFFBOT_PACKAGES="${packages[*]}" \
  "$root/tools/setup.sh" >"$ws/setup.log" 2>&1 &&
  "${clean_env[@]}" bash -c "source '$ws/devel/setup.bash' && make -C '$ws/build' -j$(nproc) tests" \
    >"$ws/tests_build.log" 2>&1; then
  # Only these packages were there: their folders alone in src, none of our others built.
  present="$(find "$ws/src" -mindepth 1 -maxdepth 1 -xtype d -printf '%f\n' | sort | paste -sd ' ' -)"
  wanted="$(printf '%s\n' "${packages[@]}" | sort | paste -sd ' ' -)"
  built_others="$(find "$root" -mindepth 1 -maxdepth 1 -name 'diffbot_*' -printf '%f\n' | sort |
    while read -r p; do
      [[ " $wanted " == *" $p "* ]] || [ ! -e "$ws/devel/share/$p" ] || echo "$p"
    done | paste -sd ' ' -)"
  # And none of their package.xml files names one of our others beyond its tests (a dependency
  # that no CMakeLists finds does not fail the build, yet the packages would not stand alone).
  undeclared="$(/usr/bin/python3 "$root/tools/check_package_graph.py" --within "$root" "${packages[@]}" |
    paste -sd ';' -)"
  if [ "$present" != "$wanted" ] || [ -n "$built_others" ]; then
    junit build.xml build failed "$((SECONDS - start))" \
      "the workspace holds more than $alone: ${present}${built_others:+ (built: $built_others)}" ""
  elif [ -n "$undeclared" ]; then
    junit build.xml build failed "$((SECONDS - start))" \
      "$alone build, but depend on packages outside them: $undeclared" ""
  else
    junit build.xml build passed "$((SECONDS - start))" "" ""
  fi
else
  cat "$ws/tests_build.log" >>"$ws/setup.log" 2>/dev/null
  junit build.xml build failed "$((SECONDS - start))" \
    "$alone alone do not build (log: $ws/setup.log)" "$ws/setup.log"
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

# The rostests in that workspace, one at a time; their cases are counted as the test node wrote
# them.
for r in "${rostests[@]}"; do
  package="${r%%/*}"
  name="${r#*/}"
  start=$SECONDS
  node_results="$ws/test_results"
  "${clean_env[@]}" ROS_TEST_RESULTS_DIR="$node_results" bash -c \
    "source '$ws/devel/setup.bash' && rostest $package $name.test" >"$ws/$name.log" 2>&1
  node_xml="$node_results/$package/rosunit-$name.xml"
  if [ -s "$node_xml" ] && grep -q '<testsuite[^>]* tests="[1-9]' "$node_xml"; then
    cp "$node_xml" "$out/$name.xml"
  else
    junit "$name.xml" "${name}_rostest" failed "$((SECONDS - start))" \
      "$name.test in the standalone workspace wrote no results (log: $ws/$name.log)" "$ws/$name.log"
  fi
done
