#!/usr/bin/env bash
# make unit: the gtests alone, the fast deterministic tier (no master, no rostest, no network):
# builds the test executables, runs every gtest registered in the workspace, and ends with the
# same closing line as make test, "N passed, N failed, N skipped" (tools/summarize_results.py).
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="/usr/bin:/bin:$PATH"
ws="${DIFFBOT_WS:-$root/build/ws}"
build="$ws/build"
results="$build/unit_results"
expect="$ws/unit_expected.txt"
# shellcheck disable=SC1091
set +u; source "$ws/devel/setup.bash"; set -u
rm -rf "$results"
mkdir -p "$results"
: >"$expect"

if ! make -C "$build" -k -j"$(nproc)" tests >"$ws/unit_build.log" 2>&1; then
  echo "unit: some test executables did not build (log: $ws/unit_build.log); their results are missing below"
fi
while read -r label; do
  package="${label%%_gtest_*}"
  name="${label#*_gtest_}"
  out="$package/gtest-$name.xml"
  printf '%s\t%s\n' "$out" "$label" >>"$expect"
  exe="$ws/devel/lib/$package/$name"
  [ -x "$exe" ] || continue  # not built: the summary names it missing
  mkdir -p "$results/$package"
  start=$SECONDS
  "$exe" --gtest_output=xml:"$results/$out" >"$results/$package/$name.log" 2>&1
  echo "unit: $label ($((SECONDS - start)) s)"
done < <(/usr/bin/python3 "$root/tools/summarize_results.py" --list-registered "$build" | grep '_gtest_')
/usr/bin/python3 "$root/tools/summarize_results.py" "$results" --expect "$expect"
