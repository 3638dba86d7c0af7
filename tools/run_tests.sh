#!/usr/bin/env bash
# Runs every test of the workspace (built by tools/setup.sh): catkin_lint, the gtests and the
# rostests, then prints "N passed, N failed" counted from the JUnit XML results.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# ROS 1 on Debian is Python 3 of /usr/bin; a python3 earlier on PATH (pyenv, venv) lacks rospy,
# and ROS tools started with "#!/usr/bin/env python3" (rostopic, hztest, ...) would pick it.
export PATH="/usr/bin:/bin:$PATH"
ws="${DIFFBOT_WS:-$root/build/ws}"
results="$ws/build/test_results"
# shellcheck disable=SC1091
set +u; source "$ws/devel/setup.bash"; set -u
rm -rf "$results"
mkdir -p "$results/lint"

# catkin_lint, recorded as one JUnit test case so it counts with the rest.
lint_log="$results/lint/catkin_lint.log"
catkin_lint -W2 --strict --explain "$root"/diffbot_* >"$lint_log" 2>&1
lint_rc=$?
/usr/bin/python3 - "$lint_log" "$lint_rc" "$results/lint/catkin_lint.xml" <<'PY'
import sys
from xml.sax.saxutils import escape
log, rc, out = open(sys.argv[1]).read(), int(sys.argv[2]), sys.argv[3]
body = '' if rc == 0 else f'<failure message="catkin_lint reported problems">{escape(log)}</failure>'
open(out, 'w').write(f'<testsuite name="catkin_lint" tests="1"><testcase classname="catkin_lint" name="all_packages">{body}</testcase></testsuite>\n')
PY
[ "$lint_rc" -eq 0 ] && echo "catkin_lint: clean" || { echo "catkin_lint: problems"; cat "$lint_log"; }

# gtests and rostests. Failures are read from the XML below, not from make's status.
catkin_make -C "$ws" run_tests -j1 >"$ws/test.log" 2>&1
echo "tests: log in $ws/test.log"

# A short run of each fuzz target (libFuzzer, ASan, UBSan); one JUnit case per target.
FUZZ_SECONDS="${FUZZ_SECONDS:-10}" "$root/tools/fuzz.sh" "$results/fuzz" >"$ws/fuzz.log" 2>&1
echo "fuzz: log in $ws/fuzz.log"

# Benchmarks are not timed tests: a short smoke run must complete and emit its whole table.
bench_log="$results/bench/bench_smoke.log"
mkdir -p "$results/bench"
BENCH_RESULTS="$ws/bench_smoke" "$root/tools/bench.sh" --smoke >"$bench_log" 2>&1
bench_rc=$?
/usr/bin/python3 - "$bench_log" "$bench_rc" "$results/bench/bench_smoke.xml" <<'PY'
import sys
from xml.sax.saxutils import escape
log, rc, out = open(sys.argv[1]).read(), int(sys.argv[2]), sys.argv[3]
body = '' if rc == 0 else f'<failure message="tools/bench.sh --smoke failed">{escape(log)}</failure>'
open(out, 'w').write(f'<testsuite name="bench" tests="1"><testcase classname="bench" name="smoke">{body}</testcase></testsuite>\n')
PY
echo "bench smoke: $([ $bench_rc -eq 0 ] && echo ok || echo FAILED), log in $bench_log"

# The four-point experiment on two hosts (network namespaces, one master): three JUnit cases that
# the script writes itself (all skipped where no namespaces can be made; b and c where neither
# kernel netem nor the user-space relay can be had). Should it end without writing them, one
# failed case records that.
two_host_log="$results/two_host/two_host.log"
mkdir -p "$results/two_host"
"$root/tools/two_host_test.sh" "$results/two_host/two_host.xml" "$ws/two_host" >"$two_host_log" 2>&1
two_host_rc=$?
if [ ! -s "$results/two_host/two_host.xml" ]; then
  /usr/bin/python3 - "$two_host_log" "$two_host_rc" "$results/two_host/two_host.xml" <<'PY'
import re, sys
from xml.sax.saxutils import escape
log, rc, out = open(sys.argv[1], errors='replace').read(), int(sys.argv[2]), sys.argv[3]
log = re.sub('[\x00-\x08\x0b\x0c\x0e-\x1f]', '', log)
body = f'<failure message="tools/two_host_test.sh ended with status {rc} and wrote no results">{escape(log)}</failure>'
open(out, 'w').write(f'<testsuite name="two_host" tests="1"><testcase classname="two_host" name="script">{body}</testcase></testsuite>\n')
PY
fi
grep -E '^two_host: [abc]_[a-z_]+ +(passed|failed|skipped) ' "$two_host_log" || echo "two_host: no result"
echo "two hosts: log in $two_host_log"
/usr/bin/python3 "$root/tools/summarize_results.py" "$results"
