#!/usr/bin/env bash
# Runs every test of the workspace (built by tools/setup.sh): catkin_lint, the gtests and the
# rostests, the summariser's own tests, the fuzz targets, the bench smoke run, the controller and the
# simulator each built and tested alone, and the two-host cases. The last line is "N passed, N failed, N skipped", counted by tools/summarize_results.py
# from the JUnit XML results, after the skipped cases (with their reasons) and the failures.
#
# Every registered test must leave a result, or the run fails naming it: the expected set is
# what catkin registered (the build's CTestTestfile.cmake files) plus what the scripts list
# (tools/fuzz.sh --list, tools/standalone_build.sh <check> --list, tools/two_host_test.sh --list)
# plus the cases this script writes itself.
# A test build that fails is a failed case naming the files the compiler rejected; the tests
# that did build still run. Exit code: 0 when every expected result is there and nothing failed.
# Every master and node runs in a network namespace of the run's own (tools/private_ros.sh).
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=private_ros.sh
source "$root/tools/private_ros.sh"
private_ros "$0" "$@"
# ROS 1 on Debian is Python 3 of /usr/bin; a python3 earlier on PATH (pyenv, venv) lacks rospy,
# and ROS tools started with "#!/usr/bin/env python3" (rostopic, hztest, ...) would pick it.
export PATH="/usr/bin:/bin:$PATH"
ws="${DIFFBOT_WS:-$root/build/ws}"
build="$ws/build"
results="$build/test_results"
expect="$ws/expected_results.txt"
# shellcheck disable=SC1091
set +u; source "$ws/devel/setup.bash"; set -u
rm -rf "$results"
mkdir -p "$results"
: >"$expect"

# junit <out.xml relative to results> <suite> <case> <passed|failed|skipped> <message> <log>:
# one case written by tools/junit.py, and expected by the summary.
junit() {
  mkdir -p "$(dirname "$results/$1")"
  /usr/bin/python3 "$root/tools/junit.py" "$results/$1" "$2" "$3" "$4" 0 "$5" "$6" ""
  expect_result "$1" "$2 $3"
}
# expect_result <path relative to results>[#case] <label>
expect_result() { printf '%s\t%s\n' "$1" "$2" >>"$expect"; }

# 1. catkin_lint over every package folder (diffbot_msgs, diffbot_description, diffbot_testing,
#    diffbot_sim, diffbot_control, diffbot_identification, diffbot_experiments, diffbot_bringup), one case.
lint_log="$ws/catkin_lint.log"
if catkin_lint -W2 --strict --explain "$root"/diffbot_* >"$lint_log" 2>&1; then
  junit lint/catkin_lint.xml catkin_lint all_packages passed "" ""
  echo "catkin_lint: clean"
else
  junit lint/catkin_lint.xml catkin_lint all_packages failed "catkin_lint reported problems" "$lint_log"
  echo "catkin_lint: problems"; cat "$lint_log"
fi

# 1b. Every dependency key of every package.xml resolves on Noetic (rosdep install needs it),
#     against the offline rosdep data in ../shared/rosdistro (DIFFBOT_ROSDISTRO); skipped, saying
#     so, where that folder is absent.
mkdir -p "$results/rosdep"
/usr/bin/python3 "$root/tools/check_rosdep_keys.py" "$root" "${DIFFBOT_ROSDISTRO:-$root/../shared/rosdistro}" \
  "$results/rosdep/rosdep_keys.xml"
expect_result rosdep/rosdep_keys.xml "rosdep keys"

# 1b'. Every package depends only on those of its row of the layout (README.md), test dependencies
#      aside: package.xml, CMakeLists paths, includes (tools/check_package_graph.py); one case. Its
#      own test shows it catches each kind of violation on a copy with one injected.
graph_log="$ws/check_package_graph.log"
if /usr/bin/python3 "$root/tools/check_package_graph.py" "$root" >"$graph_log" 2>&1; then
  junit layout/package_graph.xml layout package_graph passed "" ""
else
  junit layout/package_graph.xml layout package_graph failed "$(tail -n1 "$graph_log")" "$graph_log"
fi
tail -n1 "$graph_log"
graph_tests="tools/check_package_graph.xml"
mkdir -p "$results/tools"
/usr/bin/python3 "$root/tools/test_check_package_graph.py" --gtest_output=xml:"$results/$graph_tests" \
  >"$ws/check_package_graph_tests.log" 2>&1
expect_result "$graph_tests" "tools/test_check_package_graph.py"

# 1c. Every relative link and image of the Markdown files (README.md, docs/*.md, */README.md)
#     names an existing file or folder; one case, written by the script itself.
/usr/bin/python3 "$root/tools/check_links.py" --junit "$results/links/readme_links.xml" >"$ws/check_links.log" 2>&1
expect_result links/readme_links.xml "docs links"
tail -n1 "$ws/check_links.log"

# The build's cached environment (catkin_generated/setup_cached.sh, which every test runs in) is
# written when CMake configures; after the workspace's first build it lacks the devel space's
# Python path, and Python nodes of the tests could not import diffbot_msgs. Configure once more,
# in the sourced environment (catkin_make does the same).
if ! (cd "$build" && cmake . >"$ws/cmake_reconfigure.log" 2>&1); then
  echo "tests: cmake reconfigure FAILED (log: $ws/cmake_reconfigure.log)"
  junit build/cmake_reconfigure.xml build cmake_reconfigure failed "cmake . in $build failed" "$ws/cmake_reconfigure.log"
fi

# 2. The test executables. -k: what builds still runs; what does not is named here and has no
#    result below, which the summary reports as well.
build_log="$ws/tests_build.log"
if make -C "$build" -k -j"$(nproc)" tests >"$build_log" 2>&1; then
  echo "tests build: ok (log: $build_log)"
else
  # Compiler and linker errors name the file; the packages are symlinked into $ws/src.
  files="$(grep -oE '^[^ :]+\.(c|cc|cpp|cxx|h|hpp):[0-9]+(:[0-9]+)?: (fatal )?error' "$build_log" |
    cut -d: -f1 | sed "s|^$ws/src/||; s|^$root/||" | sort -u | paste -sd ' ' -)"
  targets="$(grep -E '\*\*\* \[' "$build_log" | grep -oE 'CMakeFiles/[^/ ]+\.dir' |
    sed 's|CMakeFiles/||; s|\.dir$||' | grep -vx tests | sort -u | paste -sd ' ' -)"
  message="the tests' build failed${files:+ in $files}${targets:+ (targets: $targets)}"
  echo "tests build: FAILED: $message (log: $build_log)"
  junit build/tests_build.xml build tests failed "$message" "$build_log"
fi

# 3. gtests and rostests, one at a time (rostests start masters and time-critical nodes).
#    Each registered test by its own target run_tests_<package>_<type>_<name>, which needs only its
#    own executable: catkin's run_tests first builds every test, so one test that does not compile
#    would keep all the others from running. Results are read from the XML below, not from make's
#    status (a failing test fails make).
mapfile -t registered < <(/usr/bin/python3 "$root/tools/summarize_results.py" --list-registered "$build")
make -C "$build" -k -j1 "${registered[@]/#/run_tests_}" >"$ws/test.log" 2>&1
echo "gtests and rostests: log in $ws/test.log"

# 4. The summariser's own tests on synthetic result folders.
summary_tests="tools/summarize_results.xml"
mkdir -p "$results/tools"
/usr/bin/python3 "$root/tools/test_summarize_results.py" --gtest_output=xml:"$results/$summary_tests" \
  >"$ws/summarize_tests.log" 2>&1
expect_result "$summary_tests" "tools/test_summarize_results.py"
echo "summariser tests: log in $ws/summarize_tests.log"

# 5. tools/demo.sh beside a running ROS system: that system is left as it was, and nothing the
#    demo starts can be reached from another host.
keeps_tests="tools/keeps_to_itself.xml"
/usr/bin/python3 "$root/tools/test_keeps_to_itself.py" --gtest_output=xml:"$results/$keeps_tests" \
  >"$ws/keeps_to_itself.log" 2>&1
expect_result "$keeps_tests" "tools/test_keeps_to_itself.py"
echo "demo beside a running ROS system: log in $ws/keeps_to_itself.log"

# 6. A short run of each fuzz target (libFuzzer, ASan, UBSan); one case per target.
while read -r target; do
  expect_result "fuzz/fuzz_$target.xml" "fuzz target $target"
done < <("$root/tools/fuzz.sh" --list)
FUZZ_SECONDS="${FUZZ_SECONDS:-10}" "$root/tools/fuzz.sh" "$results/fuzz" >"$ws/fuzz.log" 2>&1
echo "fuzz: log in $ws/fuzz.log"

# 7. Benchmarks are not timed tests: the smoke run proves every measurement works and is sane.
bench_log="$ws/bench_smoke.log"
if BENCH_RESULTS="$ws/bench_smoke" "$root/tools/bench.sh" --smoke >"$bench_log" 2>&1; then
  junit bench/bench_smoke.xml bench smoke passed "" ""
  echo "bench smoke: ok, log in $bench_log"
else
  junit bench/bench_smoke.xml bench smoke failed "tools/bench.sh --smoke failed: $(grep -m1 'bench: FAILED' "$bench_log")" \
    "$bench_log"
  echo "bench smoke: FAILED, log in $bench_log"
fi

# 7b. The controller and the simulator each stand alone (tools/standalone_build.sh): the controller
#     with diffbot_msgs + diffbot_testing, the simulator with diffbot_msgs + diffbot_description +
#     diffbot_testing, each in a workspace of its own; their gtests and the package's rostests there.
mapfile -t alone_checks < <("$root/tools/standalone_build.sh" --checks)
for check in "${alone_checks[@]}"; do
  while read -r file; do
    expect_result "$file" "standalone $check $file"
  done < <("$root/tools/standalone_build.sh" "$check" --list)
  "$root/tools/standalone_build.sh" "$check" "$results" "$ws/../standalone_$check" >"$ws/standalone_$check.log" 2>&1
  echo "$("$root/tools/standalone_build.sh" "$check" --describe): log in $ws/../standalone_$check"
done

# 8. The four-point experiment on two hosts (network namespaces, one master); the script writes
#    its cases itself (skipped with their reason where no namespace or impairment can be had).
two_host_log="$ws/two_host.log"
two_host_xml="two_host/two_host.xml"
while read -r case_name; do
  expect_result "$two_host_xml#$case_name" "two-host case $case_name"
done < <("$root/tools/two_host_test.sh" --list)
mkdir -p "$results/two_host"
"$root/tools/two_host_test.sh" "$results/$two_host_xml" "$ws/two_host" >"$two_host_log" 2>&1
two_host_rc=$?
if [ ! -s "$results/$two_host_xml" ]; then
  junit two_host/two_host_script.xml two_host script failed \
    "tools/two_host_test.sh ended with status $two_host_rc and wrote no results" "$two_host_log"
fi
grep -E '^two_host: [abc]_[a-z_]+ +(passed|failed|skipped) ' "$two_host_log" || echo "two_host: no result"
echo "two hosts: log in $two_host_log"

/usr/bin/python3 "$root/tools/summarize_results.py" "$results" --ctest "$build" --expect "$expect"
