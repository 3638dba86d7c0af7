#!/usr/bin/env bash
# The paper's four-point experiment, headless: runs four_points.launch, checks summary.csv,
# draws the figures. Usage: tools/demo.sh <results_dir> [extra roslaunch args, e.g. record:=true]
# With record:=true it also leaves diffbot.bag, and rviz.mp4 and rviz_final.png made from it.
# It runs on a master of its own in a network namespace of its own (tools/private_ros.sh), so a
# ROS system already running here is neither joined nor disturbed; DIFFBOT_USE_MASTER=1 joins the
# master at ROS_MASTER_URI instead.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=private_ros.sh
source "$root/tools/private_ros.sh"
private_ros "$0" "$@"
# ROS 1 on Debian is Python 3 of /usr/bin; a python3 earlier on PATH (pyenv, venv) lacks rospy,
# and ROS tools started with "#!/usr/bin/env python3" (rostopic, hztest, ...) would pick it.
export PATH="/usr/bin:/bin:$PATH"
ws="${DIFFBOT_WS:-$root/build/ws}"
results="$(mkdir -p "${1:-$root/results}" && cd "${1:-$root/results}" && pwd)"
shift || true
# shellcheck disable=SC1091
set +u; source "$ws/devel/setup.bash"; set -u
rm -f "$results"/goal_*.csv "$results/summary.csv"

echo "demo: four-point experiment (A, B, C, D), results in $results"
start_ms=$(($(date +%s%N) / 1000000))
# roslaunch starts the master at ROS_MASTER_URI (private_ros chose a free port for it).
roslaunch diffbot_bringup four_points.launch results_dir:="$results" "$@" >"$results/roslaunch.log" 2>&1
end_ms=$(($(date +%s%N) / 1000000))

if [ ! -s "$results/summary.csv" ]; then
  tail -n 40 "$results/roslaunch.log"
  echo "demo: FAILED, no summary.csv (log: $results/roslaunch.log)"
  exit 1
fi
# The runner's own lines. The launch ends when the runner (a required node) exits, which roslaunch
# reports as "REQUIRED process [scenario_runner] has died!" even when it ended well: say it plainly.
grep -E 'scenario|goal ' "$results/roslaunch.log" | sed 's/\x1b\[[0-9;]*m//g' | grep -v '^\s*$' |
  grep -vE 'REQUIRED process|process has died|Initiating shutdown' || true
# roslaunch writes "process has finished cleanly" after it for exit code 0, "process has died
# [pid P, exit code N, ...]" otherwise.
runner_end="$(sed 's/\x1b\[[0-9;]*m//g' "$results/roslaunch.log" | grep -A1 'REQUIRED process \[scenario_runner' | tail -n 1)"
case "$runner_end" in
  *"finished cleanly"*) runner_exit=0 ;;
  *"exit code"*) runner_exit="$(echo "$runner_end" | grep -oE 'exit code -?[0-9]+' | grep -oE -- '-?[0-9]+$')" ;;
  *) runner_exit="" ;;
esac
echo "demo: the scenario runner ended with exit code ${runner_exit:-unknown}, and roslaunch with it"
echo "demo: roslaunch wall time $(((end_ms - start_ms) / 1000)).$(((end_ms - start_ms) % 1000 / 100)) s (start-up included)"
/usr/bin/python3 "$root/diffbot_experiments/scripts/plot_results.py" "$results" || { echo "demo: plotting failed"; exit 1; }
/usr/bin/python3 - "$results/summary.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for r in rows:
    print(f"  goal {r['goal']}: reached={r['reached']} time={float(r['time_to_reach']):.2f} s "
          f"position error={1000*float(r['position_error']):.2f} mm yaw error={float(r['yaw_error']):.4f} rad "
          f"min v={float(r['min_v']):.3f} m/s")
ok = rows and all(r['reached'] == '1' for r in rows)
print('demo: all goals reached' if ok else 'demo: NOT every goal was reached')
sys.exit(0 if ok else 1)
PY
rc=$?
if [[ " $* " == *" record:=true "* ]]; then
  if [ -s "$results/diffbot.bag" ]; then
    echo "demo: replaying diffbot.bag into rviz on a virtual display (video and screenshot)"
    "$root/diffbot_bringup/scripts/record_rviz.sh" "$results/diffbot.bag" "$results" ||
      { echo "demo: rviz recording failed"; rc=1; }
  else
    echo "demo: record:=true but no $results/diffbot.bag was written"; rc=1
  fi
fi
echo "demo: CSVs, summary.csv and figures (fig6_paths.png, fig7_pose_A.png, fig8_velocities_A.png) are in $results"
exit $rc
