#!/usr/bin/env bash
# Benchmarks, printed as one table and written to results/bench.csv (name,value,unit):
#   model step and simulated second (Google Benchmark, one core), roscpp ping-pong round trip,
#   real-time factor of the simulator alone and with the controller in its own process or as
#   nodelets in one manager (paced and lockstep), the bound of the lockstep rows (lockstep_bound:
#   their messages alone), peak memory of each node, fleets of 1, 10 and 100
#   robots (RTF, wall time per simulated second, CPU), a fleet of 100 sent to goals, the
#   four-point experiment end to end, and the sweep's batch engine (runs and simulated
#   robot-seconds per wall second, on 1 and 2 threads) and tune on the heavy robot (its wall time).
#   tools/bench.sh            full run (a few minutes)
#   tools/bench.sh --smoke    short windows: checks that every benchmark runs and the table is complete
# Either way the script fails (exit 1, "bench: FAILED: ..." naming the row) when a measurement
# fails or gives a value that is not a positive finite number, or when a goal is not reached: a
# smoke run proves that the benchmark works, not how fast the machine is.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# Our own master on a free port in a network namespace of our own (tools/private_ros.sh), so a
# running ROS system is neither joined nor disturbed.
# shellcheck source=private_ros.sh
source "$root/tools/private_ros.sh"
private_ros "$0" "$@"
# ROS 1 on Debian is Python 3 of /usr/bin; a python3 earlier on PATH (pyenv, venv) lacks rospy,
# and ROS tools started with "#!/usr/bin/env python3" (rostopic, hztest, ...) would pick it.
export PATH="/usr/bin:/bin:$PATH"
ws="${DIFFBOT_WS:-$root/build/ws}"
out="${BENCH_RESULTS:-$root/results}"
smoke=0; [ "${1:-}" = "--smoke" ] && smoke=1
window=5; pings=5000; min_time=0.5; fleets="1 10 100"; big=100; repetitions=5
sweep_grid="$root/diffbot_experiments/config/sweeps/bench.yaml"
# The smoke run has every row of the table, with small fleets so it stays short.
if [ $smoke = 1 ]; then window=1; pings=500; min_time=0.05; fleets="1 2 3"; big=3; repetitions=3
  sweep_grid="$root/diffbot_experiments/config/sweeps/default.yaml"; fi
mkdir -p "$out"
set +u; source "$ws/devel/setup.bash"; set -u
csv="$out/bench.csv"
echo "name,value,unit" >"$csv"
fail() { echo "bench: FAILED: $*"; exit 1; }
# row <name> <value> <unit>: every value of the table is a positive finite number.
row() {
  /usr/bin/python3 -c 'import math, sys; v = float(sys.argv[1]); sys.exit(0 if math.isfinite(v) and v > 0 else 1)' \
    "$2" 2>/dev/null || fail "$1: '$2' is not a positive finite number"
  echo "$1,$2,$3" >>"$csv"; printf '  %-52s %10s %s\n' "$1" "$2" "$3"
}
# rtf_row <name> <namespace> <launch file> <args...>: the RTF of a configuration, its failure fatal.
rtf_row() {
  local name=$1 value; shift
  value=$(rtf_of "$@") || fail "$name: $value"
  row "$name" "$value" x
}

port="${ROS_MASTER_URI##*:}"
port="${port%%/*}"
pids=()
cleanup() { for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null; done; sleep 1;
            for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done; }
trap cleanup EXIT
rosparam list >/dev/null 2>&1 || { rosmaster --core -p "$port" >/dev/null 2>&1 & pids+=($!); }
for _ in $(seq 100); do rosparam list >/dev/null 2>&1 && break; sleep 0.1; done
rosparam list >/dev/null 2>&1 || fail "no master on port $port"

echo "bench: $(date -u +%Y-%m-%dT%H:%MZ) on $(nproc) cores ($(uname -m)), results in $csv"
# 1. Model (Google Benchmark, pinned to one core).
bench="$ws/devel/lib/diffbot_sim/bench_diff_drive_model"
[ -x "$bench" ] || fail "$bench not built"
# Every benchmark repeated; the rows are the medians. The generic RK4 is the step as it was
# (rk4Step over the 7-vector derivative, the same bits): the baseline, measured in the same run.
taskset -c 0 "$bench" --benchmark_min_time="$min_time" --benchmark_repetitions="$repetitions" \
  --benchmark_report_aggregates_only=true --benchmark_out="$out/bench_model.json" \
  --benchmark_out_format=json >/dev/null 2>&1 || fail "bench_diff_drive_model"
/usr/bin/python3 - "$out/bench_model.json" >"$csv.tmp" <<'PY' || fail "reading bench_model.json"
import json, sys
runs = {b['run_name']: b for b in json.load(open(sys.argv[1]))['benchmarks'] if b.get('aggregate_name') == 'median'}
scale = {'ns': 1.0, 'us': 1e3, 'ms': 1e6}
for name, label, unit, div in [('BM_ModelStep', 'model step (RK4; CPU; median)', 'ns', 1.0),
                               ('BM_ModelStepGenericRk4', 'model step before: generic 7-vector RK4 (CPU; median)', 'ns', 1.0),
                               ('BM_StepTrigonometry', '4 libm sin/cos pairs: what the step computed before; now 1 (CPU; median)', 'ns', 1.0),
                               ('BM_SimulatedSecond', 'one simulated second at 1 kHz (CPU)', 'us', 1e3),
                               ('BM_SimulatorPeriod', 'simulator period: 10 steps + watchdog (CPU)', 'us', 1e3)]:
    b = runs[name]
    print(f"{label},{b['cpu_time'] * scale[b['time_unit']] / div:.3g},{unit}")
PY
while IFS=, read -r n v u; do row "$n" "$v" "$u"; done <"$csv.tmp"; rm -f "$csv.tmp"

# 2. Round trip of one roscpp message between two processes.
rosrun diffbot_sim ping_pong pong >/dev/null 2>&1 & pong=$!; pids+=($pong)
rt=$(rosrun diffbot_sim ping_pong ping "$pings" 2>&1) || fail "ping_pong: $rt"
kill -INT $pong 2>/dev/null
row "ping-pong round trip median (tcpNoDelay)" "$(echo "$rt" | sed -E 's/.*median ([0-9.]+) us.*/\1/')" us
row "ping-pong round trip p99" "$(echo "$rt" | sed -E 's/.*p99 ([0-9.]+) us.*/\1/')" us

# 3. Real-time factors: start a configuration, read /clock against the wall clock.
rtf_of() {  # ns, extra roslaunch args...
  local ns=$1; shift
  roslaunch -p "$port" diffbot_bringup "$@" ns:="$ns" >"$out/bench_$ns.log" 2>&1 & local l=$!; pids+=($l)
  local r; r=$(rosrun diffbot_sim rtf_meter "$window" 2 2>&1) || { kill -INT $l; fail "rtf_meter ($ns): $r"; }
  echo "$(peak_kb "$ns" diffbot_sim_node) $(peak_kb "$ns" posture_controller_node)" >"$out/bench_peak_$ns"
  peak_kb "$ns" "nodelet manager" >"$out/bench_peak_${ns}_manager"
  kill -INT $l 2>/dev/null; wait $l 2>/dev/null
  rosparam delete /use_sim_time >/dev/null 2>&1
  echo "$r" | sed -E 's/.*RTF ([0-9.]+).*/\1/'
}
peak_kb() {  # namespace, executable -> VmHWM [kB] (peak resident memory); roslaunch names the log <ns>-<node>
  local pid; pid=$(pgrep -f "$2 .*__log:=[^ ]*/$1-" | head -n 1)
  [ -n "$pid" ] && awk '/VmHWM/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo nan
}
rtf_row "RTF simulator alone at realtime_factor 1" b_sim1 sim.launch realtime_factor:=1
rtf_row "RTF simulator alone as fast as possible" b_sim0 sim.launch realtime_factor:=0
rtf_row "RTF sim + controller (processes) paced at factor 0" b_paced diffbot.launch realtime_factor:=0
rtf_row "RTF sim + controller (processes) lockstep" b_lock diffbot.launch lockstep:=true realtime_factor:=0
read -r peak_sim peak_ctl <"$out/bench_peak_b_lock" || fail "no peak memory of the lockstep run"
rtf_row "RTF sim + controller (processes) lockstep without rsp/path" b_lean diffbot.launch lockstep:=true \
  realtime_factor:=0 visualisation:=false
row "peak memory diffbot_sim_node (VmHWM)" "$peak_sim" kB
row "peak memory posture_controller_node (VmHWM)" "$peak_ctl" kB
rtf_row "RTF sim + controller (nodelets) paced at factor 0" b_npaced diffbot.launch nodelet:=true realtime_factor:=0 \
  visualisation:=false
rtf_row "RTF sim + controller (nodelets) lockstep" b_nlock diffbot.launch nodelet:=true lockstep:=true \
  realtime_factor:=0 visualisation:=false
row "peak memory nodelet manager with sim + controller (VmHWM)" "$(cat "$out/bench_peak_b_nlock_manager")" kB

# 3b. The bound of the lockstep rows: lockstep_bound carries the contract's messages of a period
#     (odometry twice, /clock and /tf twice, a command per robot) with no model, no law and no
#     other topic, on sim time as the launch files run it. Its RTF is what roscpp alone allows.
bound_row() {  # name, lockstep_bound args...
  local name=$1 r; shift
  r=$(rosrun diffbot_sim lockstep_bound --seconds "$window" "$@" 2>&1) || fail "$name: $r"
  row "$name" "$(echo "$r" | sed -E 's/.*RTF ([0-9.e+]+).*/\1/')" x
}
# bound_processes_row <name> <controller's args> <simulator's args...>: the two sides in two processes.
bound_processes_row() {
  local name=$1 ctl_args=$2 ctl; shift 2
  # shellcheck disable=SC2086  # the controller's args are words
  rosrun diffbot_sim lockstep_bound --role controller $ctl_args >/dev/null 2>&1 & ctl=$!; pids+=($ctl)
  bound_row "$name" --role sim "$@"
  kill -INT $ctl 2>/dev/null; wait $ctl 2>/dev/null
}
rosparam set /use_sim_time true
# The controller's side keeps its clock as posture_controller_node does in diffbot.launch's lockstep
# (~clock_from_odom: from the odometry, no /clock); the second row as it did before, from /clock.
bound_processes_row "bound (lockstep_bound): two processes, TF to the controller" "--tf-listener --clock-from-odom"
bound_processes_row "bound (lockstep_bound): two processes, TF and /clock to the controller (its clock before)" \
  --tf-listener
bound_processes_row "bound (lockstep_bound): two processes" --clock-from-odom
# With joint_states, and the real robot_state_publisher and path_publisher on its robot_0 topics.
"$root/diffbot_description/scripts/diffbot_description.py" >"$out/bench_bound_robot.urdf" || fail "the robot description"
rosparam set -t "$out/bench_bound_robot.urdf" /robot_0/robot_description
ROS_NAMESPACE=robot_0 rosrun robot_state_publisher robot_state_publisher >/dev/null 2>&1 & bound_rsp=$!; pids+=($bound_rsp)
ROS_NAMESPACE=robot_0 rosrun diffbot_bringup path_publisher >/dev/null 2>&1 & bound_path=$!; pids+=($bound_path)
for _ in $(seq 100); do
  rostopic info /robot_0/joint_states 2>/dev/null | grep -q "robot_state_publisher" &&
    rostopic info /robot_0/odom 2>/dev/null | grep -q "path_publisher" && break
  sleep 0.1
done
bound_processes_row "bound (lockstep_bound): two processes with rsp and path_publisher" "--tf-listener --clock-from-odom" \
  --joint-states
kill -INT $bound_rsp $bound_path 2>/dev/null; wait $bound_rsp $bound_path 2>/dev/null
bound_row "bound (lockstep_bound): one robot, two threads of a manager" --robots 1 --threads 2
bound_row "bound (lockstep_bound): one robot, one thread" --robots 1 --threads 1
bound_row "bound (lockstep_bound): fleet of 10, one thread" --robots 10 --threads 1
bound_row "bound (lockstep_bound): fleet of $big, two threads" --robots "$big" --threads 2
bound_row "bound (lockstep_bound): fleet of $big, one thread" --robots "$big" --threads 1
bound_row "bound (lockstep_bound): fleet of $big, one message per period (not the contract)" --robots "$big" --batched
rosparam delete /use_sim_time >/dev/null 2>&1

# 4. Fleets: N robots in one simulator and one controller group (fleet.launch), no goals: the
#    steady cost. RTF, wall time per simulated second and CPU (all processes of the fleet, in % of
#    one core) over the same window.
cpu_ticks() {  # namespace -> utime + stime of its processes [clock ticks]
  local total=0 pid
  for pid in $(pgrep -f "__log:=[^ ]*/$1-"); do
    total=$((total + $(awk '{print $14 + $15}' "/proc/$pid/stat" 2>/dev/null || echo 0)))
  done
  echo $total
}
fleet_of() {  # label, robots, extra roslaunch args... -> rows
  local label=$1 n=$2; shift 2
  local ns="b_fleet_${label// /_}_$n"; ns=${ns//[^A-Za-z0-9_]/_}
  roslaunch -p "$port" diffbot_bringup fleet.launch ns:="$ns" robots:="$n" goals:=false "$@" \
    >"$out/bench_$ns.log" 2>&1 & local l=$!; pids+=($l)
  local last="/$ns/robot_$((n - 1))/controller_state" ok=0
  for _ in $(seq 600); do
    rostopic info "$last" 2>/dev/null | grep -q " \* /" && { ok=1; break; }
    sleep 0.1
  done
  [ $ok = 1 ] || { kill -INT $l; fail "fleet $label N=$n: $last never appeared"; }
  local hz; hz=$(getconf CLK_TCK)
  local c0 t0 c1 t1 r
  c0=$(cpu_ticks "$ns"); t0=$(date +%s%N)
  r=$(rosrun diffbot_sim rtf_meter "$window" 1 2>&1) || { kill -INT $l; fail "rtf_meter (fleet $label N=$n): $r"; }
  c1=$(cpu_ticks "$ns"); t1=$(date +%s%N)
  local kb=0 pid
  for pid in $(pgrep -f "__log:=[^ ]*/$ns-"); do
    kb=$((kb + $(awk '/VmHWM/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo 0)))
  done
  kill -INT $l 2>/dev/null; wait $l 2>/dev/null
  rosparam delete /use_sim_time >/dev/null 2>&1
  local sim wall
  sim=$(echo "$r" | sed -E 's/.*sim ([0-9.]+) s in.*/\1/'); wall=$(echo "$r" | sed -E 's/.* in ([0-9.]+) s wall.*/\1/')
  row "fleet $label N=$n: RTF" "$(echo "$r" | sed -E 's/.*RTF ([0-9.]+).*/\1/')" x
  row "fleet $label N=$n: wall time per simulated second" "$(/usr/bin/python3 -c "print(f'{1000 * $wall / $sim:.3g}')")" ms
  # CPU over the whole interval between the two readings (rtf_meter's start-up and warm-up included)
  row "fleet $label N=$n: CPU of all its processes" "$(/usr/bin/python3 -c "print(f'{100 * ($c1 - $c0) / $hz / (($t1 - $t0) / 1e9):.3g}')")" "% of a core"
  row "fleet $label N=$n: peak memory of all its processes (VmHWM)" "$kb" kB
}
for n in $fleets; do
  fleet_of "nodelets factor 1" "$n" nodelet:=true realtime_factor:=1
  fleet_of "nodelets lockstep" "$n" nodelet:=true lockstep:=true realtime_factor:=0
done
fleet_of "processes factor 1" "$big" nodelet:=false realtime_factor:=1
fleet_of "processes lockstep" "$big" nodelet:=false lockstep:=true realtime_factor:=0

# 5. A fleet of 100 (3 in the smoke run) sent to its goals (A-D, robot i gets goal i mod 4) in lockstep, end to end.
start=$(date +%s%N)
roslaunch -p "$port" diffbot_bringup fleet.launch ns:=b_fleet_goals robots:="$big" lockstep:=true realtime_factor:=0 \
  results_file:="$out/bench_fleet_goals.csv" >"$out/bench_fleet_goals.log" 2>&1 || fail "fleet.launch with goals"
end=$(date +%s%N)
rosparam delete /use_sim_time >/dev/null 2>&1
[ -s "$out/bench_fleet_goals.csv" ] || fail "fleet goals: no results file"
fleet_reached=$(awk -F, 'NR > 1 && $6 == 1' "$out/bench_fleet_goals.csv" | wc -l)
row "fleet of $big (nodelets, lockstep) to its goals: goals reached" "$fleet_reached" "of $big"
[ "$fleet_reached" -eq "$big" ] || fail "fleet of $big to its goals: only $fleet_reached reached"
row "fleet of $big (nodelets, lockstep) to its goals: roslaunch to exit" "$(( (end - start) / 1000000 ))" ms

# 6. The four-point experiment end to end (start-up included), lockstep at full speed.
start=$(date +%s%N)
roslaunch -p "$port" diffbot_bringup four_points.launch ns:=b_four results_dir:="$out/bench_four_points" \
  >"$out/bench_four_points.log" 2>&1 || fail "four_points.launch"
end=$(date +%s%N)
[ -s "$out/bench_four_points/summary.csv" ] || fail "four_points: no summary.csv"
reached=$(awk -F, 'NR > 1 && $5 == 1' "$out/bench_four_points/summary.csv" | wc -l)
row "four-point experiment: roslaunch to exit" "$(( (end - start) / 1000000 ))" ms
row "four-point experiment: goals reached" "$reached" "of 4"
[ "$reached" -eq 4 ] || fail "four-point experiment: only $reached of 4 goals reached"
# The runner logs "scenario ..." when it starts the first goal and one line per goal result.
goals_ms=$(sed 's/\x1b\[[0-9;]*m//g' "$out/bench_four_points.log" | /usr/bin/python3 -c '
import re, sys
t = [float(m.group(1)) for line in sys.stdin if "scenario_runner: " in line
     for m in [re.search(r"\[ INFO\] \[([0-9.]+)", line)] if m]
print(f"{(t[-1] - t[0]) * 1000:.0f}" if len(t) > 1 else "nan")')
row "four-point experiment: first goal to last result" "$goals_ms" ms
# 7. The sweep: the batch engine in-process (no messages), the fixed grid of
#    config/sweeps/bench.yaml (13448 runs, 72,000 simulated robot-seconds; the smoke run takes
#    the smaller default grid), on 2 threads and on 1.
sweep_row() {  # threads
  local r
  r=$(rosrun diffbot_experiments sweep --grid "$sweep_grid" --threads "$1" --no-png --output "$out/bench_sweep_$1" 2>&1) ||
    fail "sweep on $1 threads: $r"
  echo "$r" | grep -q " 0 not;" || fail "sweep on $1 threads: a run did not reach its goal: $r"
  local robot_s wall runs_s rate per
  robot_s=$(echo "$r" | sed -nE 's/.* ([0-9.]+) robot-seconds simulated.*/\1/p')
  wall=$(echo "$r" | sed -nE 's/.* in ([0-9.]+) s wall.*/\1/p')
  runs_s=$(echo "$r" | sed -nE 's/.*: ([0-9.]+) runs\/s.*/\1/p')
  rate=$(echo "$r" | sed -nE 's/.* ([0-9.]+) robot-s\/s.*/\1/p')
  per=$(echo "$r" | sed -nE 's/.*\(([0-9.]+) per thread\).*/\1/p')
  row "sweep on $1 thread(s): simulated robot-seconds of the grid" "$robot_s" s
  row "sweep on $1 thread(s): wall time" "$wall" s
  row "sweep on $1 thread(s): runs per second" "$runs_s" "1/s"
  row "sweep on $1 thread(s): simulated robot-seconds per wall second" "$rate" x
  row "sweep on $1 thread(s): the same per thread" "$per" x
}
sweep_row 2
sweep_row 1
# 8. tune: K1, K2, K3 for diffbot_description's heavy robot on the default grid (docs/TUNE.md) on
#    2 threads, without the maps: the whole command's wall time (under 60 s) and the p95 time to
#    reach of both gain sets. The smoke run gives the search a budget of 1 grid.
tune_budget=24; [ $smoke = 1 ] && tune_budget=1
start=$(date +%s%N)
r=$(rosrun diffbot_experiments tune --config "$root/diffbot_description/config/robots/heavy.yaml" \
      --grid "$root/diffbot_experiments/config/sweeps/default.yaml" --threads 2 --budget "$tune_budget" \
      --no-png --output "$out/bench_tune" 2>"$out/bench_tune.err") || fail "tune: $(tail -1 "$out/bench_tune.err")"
end=$(date +%s%N)
echo "$r" | grep -q " 5000 of 5000 starts reached" || fail "tune: a start was not reached: $r"
row "tune (heavy, default grid, 2 threads): wall time" "$(( (end - start) / 1000000 ))" ms
row "tune (heavy, default grid): p95 to reach, tuned" "$(echo "$r" | sed -E 's/.*: p95 ([0-9.]+) s .*/\1/')" s
row "tune (heavy, default grid): p95 to reach, shipped" "$(echo "$r" | sed -E 's/.*\(shipped ([0-9.]+) s,.*/\1/')" s
rows=$(($(wc -l <"$csv") - 1))
echo "bench: $rows rows"
[ "$rows" -ge 76 ] && ! grep -q ',nan,' "$csv" || fail "table incomplete"
