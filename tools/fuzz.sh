#!/usr/bin/env bash
# Builds and runs the libFuzzer targets of the ROS-free libraries with Debian's clang:
#   diffbot_sim/fuzz/fuzz_model.cpp     (diffbot_sim_core: DiffDriveModel, ModelParams)
#   diffbot_control/fuzz/fuzz_law.cpp   (diffbot_control_core: posture law, limits, gains)
# each compiled with -fsanitize=fuzzer,address,undefined (UB is fatal) and run for a fixed time.
#
#   tools/fuzz.sh [results_dir]        short run (FUZZ_SECONDS, default 10 s per target)
#   FUZZ_SECONDS=3600 tools/fuzz.sh    long run (an hour per target)
#   tools/fuzz.sh --list               the names of the targets, one a line (what the test
#                                      runner expects a result of)
#
# Writes one JUnit XML file (fuzz_<target>.xml, one test case) per target into results_dir
# (default build/fuzz/results); a crash, a failed property (abort), a sanitizer report or a build
# error fails the case, and the script exits non-zero; so does a missing compiler (every target's
# case fails, naming it). Corpora are kept in build/fuzz/corpus/<target>
# (git-ignored), crash inputs in build/fuzz/artifacts/. Needs clang and libclang-rt-14-dev.
set -uo pipefail
targets=(fuzz_model fuzz_law)
if [ "${1:-}" = "--list" ]; then
  printf '%s\n' "${targets[@]}"
  exit 0
fi
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
results="${1:-$root/build/fuzz/results}"
seconds="${FUZZ_SECONDS:-10}"
work="$root/build/fuzz"
cxx="${FUZZ_CXX:-clang++}"
mkdir -p "$results" "$work/bin" "$work/artifacts"

flags=(-std=c++17 -O1 -g -fno-omit-frame-pointer -Wall -Wextra
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
  -I"$root/diffbot_msgs/include" -I"$root/diffbot_sim/include" -I"$root/diffbot_control/include" -I"$root/diffbot_testing/include"
  -isystem /usr/include/eigen3)
sim_core=("$root/diffbot_sim/src/diff_drive_model.cpp" "$root/diffbot_sim/src/model_params.cpp"
  "$root/diffbot_sim/src/simulator.cpp")
control_core=("$root/diffbot_control/src/controller_params.cpp" "$root/diffbot_control/src/posture_law.cpp")

# write_junit <target> <seconds taken> <failure message or empty> <log file>
write_junit() {
  local state=passed details
  [ -z "$3" ] || state=failed
  details="$(grep -E '^(#[0-9]+ +DONE|Done [0-9]+ runs)' "$4" 2>/dev/null)"
  /usr/bin/python3 "$root/tools/junit.py" "$results/fuzz_$1.xml" fuzz "$1" "$state" "$2" "$3" "$4" "$details"
}

status=0
# run_target <name> <fuzz source> <library sources...>
run_target() {
  local name="$1" source="$2"
  shift 2
  local bin="$work/bin/$name" log="$work/$name.log" corpus="$work/corpus/$name"
  mkdir -p "$corpus"
  local start end
  start=$(date +%s)
  if ! "$cxx" "${flags[@]}" "$source" "$@" -o "$bin" >"$log" 2>&1; then
    echo "fuzz: $name: build failed (log: $log)"
    write_junit "$name" 0 "build failed" "$log"
    status=1
    return
  fi
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 \
    "$bin" -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$work/artifacts/$name-" \
    "$corpus" >>"$log" 2>&1
  local rc=$?
  end=$(date +%s)
  local runs
  runs=$(grep -Eo 'Done [0-9]+ runs in [0-9]+ second' "$log" | tail -n 1)
  if [ "$rc" -ne 0 ]; then
    echo "fuzz: $name: FAILED (exit $rc, log: $log; crash input in $work/artifacts/)"
    write_junit "$name" "$((end - start))" "libFuzzer exit $rc: crash, failed property or sanitizer report" "$log"
    status=1
  else
    echo "fuzz: $name: ok (${runs:-no run count})"
    write_junit "$name" "$((end - start))" "" "$log"
  fi
}

if ! command -v "$cxx" >/dev/null 2>&1; then
  echo "fuzz: $cxx not found (apt-get install clang libclang-rt-14-dev)" | tee "$work/no_compiler.log"
  for name in "${targets[@]}"; do
    write_junit "$name" 0 "$cxx not found: the fuzz target was not built (apt-get install clang libclang-rt-14-dev)" \
      "$work/no_compiler.log"
  done
  exit 1
fi
for name in "${targets[@]}"; do
  case "$name" in
    fuzz_model) run_target "$name" "$root/diffbot_sim/fuzz/fuzz_model.cpp" "${sim_core[@]}" ;;
    fuzz_law) run_target "$name" "$root/diffbot_control/fuzz/fuzz_law.cpp" "${control_core[@]}" ;;
    *) write_junit "$name" 0 "tools/fuzz.sh lists $name but knows no sources for it" ""; status=1 ;;
  esac
done
exit "$status"
