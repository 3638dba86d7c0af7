#!/usr/bin/env bash
# record_rviz.sh: plays a recorded bag into rviz on a virtual display (no screen needed) and writes
# <results_dir>/rviz.mp4 (the whole playback) and <results_dir>/rviz_final.png (the last frame).
#
# Usage: record_rviz.sh <bag> <results_dir> [--rviz <config>] [--ns <ns>] [--rate R]
#                       [--urdf <file>] [--size WxH] [--fps N] [--hold S] [--own-master]
#   --rviz   rviz configuration (default: diffbot_description/rviz/diffbot.rviz)
#   --ns     robot namespace: rviz runs in it (remaps /tf:=tf /tf_static:=tf_static) and every
#            root-level topic of the bag except /clock and /rosout is played into it
#   --rate   playback rate factor (default 1)
#   --urdf   robot description loaded as <ns>/robot_description (default: diffbot_description/urdf/diffbot.urdf)
#   --size   virtual screen size (default 1280x800)
#   --fps    video frame rate (default 15)
#   --hold   seconds to keep recording after the bag ended (default 2)
#   --own-master  start a private master even if one is reachable at ROS_MASTER_URI
#
# A master reachable at ROS_MASTER_URI is used (after checking that nothing else publishes /clock;
# its /use_sim_time and a robot_description set here are restored on exit); otherwise a private
# one is started on a free port. /use_sim_time is set to true. When the bag lacks the TF of some
# URDF link (robot_state_publisher did not run while recording), robot_state_publisher is started
# on the bag's joint_states. The first instants of the bag are published to rviz before the video
# starts, so that its first frame shows the robot. Every wait has a deadline; every child process
# is stopped on exit (also on Ctrl-C or SIGTERM).
#
# Exit codes: 0 success, 1 usage or runtime failure, 2 a required program is missing.

set -uo pipefail

readonly PROG="record_rviz.sh"
SCRIPT_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
readonly SCRIPT_DIR

# ---- deadlines [s] -----------------------------------------------------------------------
readonly MASTER_TIMEOUT=20      # master reachable
readonly DISPLAY_TIMEOUT=15     # Xvfb accepting connections
readonly RVIZ_TIMEOUT=60        # rviz registered its subscriptions
readonly RVIZ_SETTLE=3          # rviz drawing its first frames after subscribing
readonly TOOL_TIMEOUT=30        # rosbag info, rosparam, screenshot
readonly PLAY_MARGIN=60         # beyond bag duration / rate for rosbag play
readonly STOP_TIMEOUT=10        # a child stopping after SIGINT/SIGTERM
readonly ADVERTISE_DELAY=0.3    # rosbag play -d: pause after advertising each topic [s]
readonly PRIME_MAX=1.0          # most bag time published to rviz before the video starts [s]
readonly PRIME_EXTRA=0.05       # ... beyond the first TF, odometry and joint_states message [s]
readonly PRIME_CONNECT=5        # deadline for rviz to connect to the priming publishers [s]
readonly PRIME_SETTLE=0.5       # wall time for rviz to draw the primed state [s]

usage() {
  sed -n '2,16p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
}

die() {
  echo "$PROG: error: $*" >&2
  exit 1
}

log() {
  echo "$PROG: $*" >&2
}

# ---- arguments -------------------------------------------------------------------------------
bag="" results="" rviz_config="" ns="" rate="1" urdf="" size="1280x800" fps="15" hold="2" own_master=0
positional=()
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --rviz) [ $# -ge 2 ] || die "--rviz needs a file"; rviz_config="$2"; shift 2 ;;
    --ns) [ $# -ge 2 ] || die "--ns needs a namespace"; ns="$2"; shift 2 ;;
    --rate) [ $# -ge 2 ] || die "--rate needs a number"; rate="$2"; shift 2 ;;
    --urdf) [ $# -ge 2 ] || die "--urdf needs a file"; urdf="$2"; shift 2 ;;
    --size) [ $# -ge 2 ] || die "--size needs WxH"; size="$2"; shift 2 ;;
    --fps) [ $# -ge 2 ] || die "--fps needs a number"; fps="$2"; shift 2 ;;
    --hold) [ $# -ge 2 ] || die "--hold needs seconds"; hold="$2"; shift 2 ;;
    --own-master) own_master=1; shift ;;
    --) shift; positional+=("$@"); break ;;
    -*) usage >&2; die "unknown option $1" ;;
    *) positional+=("$1"); shift ;;
  esac
done
[ ${#positional[@]} -eq 2 ] || { usage >&2; die "expected <bag> <results_dir>"; }
bag="${positional[0]}"
results="${positional[1]}"

is_number() { [[ "$1" =~ ^[0-9]+([.][0-9]+)?$ ]]; }
is_number "$rate" && awk -v r="$rate" 'BEGIN { exit !(r > 0) }' || die "--rate must be a positive number, not '$rate'"
[[ "$fps" =~ ^[0-9]+$ ]] && [ "$fps" -gt 0 ] || die "--fps must be a positive integer, not '$fps'"
is_number "$hold" || die "--hold must be a number of seconds, not '$hold'"
[[ "$size" =~ ^([0-9]+)x([0-9]+)$ ]] || die "--size must be WxH, not '$size'"
ns="${ns#/}"; ns="${ns%/}"
[ -z "$ns" ] || [[ "$ns" =~ ^[A-Za-z][A-Za-z0-9_/]*$ ]] || die "invalid namespace '$ns'"

# ---- programs ---------------------------------------------------------------------------------
# Python must be the Debian one (rosbag, rosgraph); a python3 earlier on PATH may lack them.
PYTHON=/usr/bin/python3
[ -x "$PYTHON" ] || PYTHON="$(command -v python3 || true)"

need() {
  command -v "$1" >/dev/null 2>&1 || { echo "$PROG: error: required program '$1' not found${2:+ ($2)}" >&2; exit 2; }
}
# Xvfb itself (xvfb-run only wraps it): ffmpeg and import must share rviz's display
need Xvfb "Debian package xvfb"
need rviz "Debian package rviz"
need ffmpeg "Debian package ffmpeg"
need import "ImageMagick, Debian package imagemagick"
need rosbag "Debian package python3-rosbag"
need rosparam "Debian package python3-rosparam"
need timeout "coreutils"
need awk
[ -n "$PYTHON" ] || { echo "$PROG: error: required program 'python3' not found" >&2; exit 2; }
if ! command -v rosmaster >/dev/null 2>&1 && ! command -v roscore >/dev/null 2>&1; then
  echo "$PROG: error: required program 'rosmaster' (or 'roscore') not found (Debian package ros-core or python3-rosmaster)" >&2
  exit 2
fi
"$PYTHON" -c 'import rosbag, rosgraph' 2>/dev/null ||
  { echo "$PROG: error: required Python modules 'rosbag' and 'rosgraph' not importable by $PYTHON" >&2; exit 2; }

# ---- files ------------------------------------------------------------------------------------
find_share_file() {  # <relative path in diffbot_description>; prints the first existing candidate
  local rel="$1" candidate pkg_dir
  if command -v rospack >/dev/null 2>&1; then
    pkg_dir="$(timeout 10 rospack find diffbot_description 2>/dev/null || true)"
    [ -n "$pkg_dir" ] && [ -f "$pkg_dir/$rel" ] && { echo "$pkg_dir/$rel"; return 0; }
  fi
  # without a sourced workspace: the source tree (the packages side by side), then an install
  # space (lib/diffbot_bringup/../../share/diffbot_description)
  for candidate in "$SCRIPT_DIR/../../diffbot_description/$rel" "$SCRIPT_DIR/../../share/diffbot_description/$rel"; do
    [ -f "$candidate" ] && { (cd "$(dirname "$candidate")" && echo "$PWD/$(basename "$candidate")"); return 0; }
  done
  return 1
}
[ -f "$bag" ] || die "bag not found: $bag"
[ -n "$rviz_config" ] || rviz_config="$(find_share_file rviz/diffbot.rviz)" || die "cannot find rviz/diffbot.rviz; pass --rviz"
[ -f "$rviz_config" ] || die "rviz config not found: $rviz_config"
if [ -n "$urdf" ]; then
  [ -f "$urdf" ] || die "URDF not found: $urdf"
else
  urdf="$(find_share_file urdf/diffbot.urdf)" || urdf=""
fi
mkdir -p "$results" || die "cannot create $results"
results="$(cd "$results" && pwd)"
video="$results/rviz.mp4"
screenshot="$results/rviz_final.png"

# ---- children and cleanup ---------------------------------------------------------------------
work="$(mktemp -d "${TMPDIR:-/tmp}/record_rviz.XXXXXX")" || die "cannot create a temporary directory"
declare -a child_pids=() child_names=()
ok=0
restore_sim_time=""   # "", or the value (or "unset") of /use_sim_time on a master we did not start
loaded_description="" # the robot_description parameter we set on a master we did not start

start_child() {  # <name> <command...>: runs in the background, output to $work/<name>.log
  local name="$1"; shift
  "$@" </dev/null >"$work/$name.log" 2>&1 &
  child_pids+=("$!")
  child_names+=("$name")
}

child_pid() {  # <name>
  local i
  for i in "${!child_names[@]}"; do
    [ "${child_names[$i]}" = "$1" ] && { echo "${child_pids[$i]}"; return 0; }
  done
  return 1
}

stop_pid() {  # <pid> <signal>: signal, wait up to STOP_TIMEOUT, then SIGKILL
  local pid="$1" signal="$2" waited=0
  kill -0 "$pid" 2>/dev/null || { wait "$pid" 2>/dev/null; return 0; }
  kill "-$signal" "$pid" 2>/dev/null
  while kill -0 "$pid" 2>/dev/null && [ "$waited" -lt $((STOP_TIMEOUT * 10)) ]; do
    sleep 0.1
    waited=$((waited + 1))
  done
  kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  return 0
}

cleanup() {
  local status=$? i
  trap - EXIT INT TERM HUP
  # newest first: players and recorders before rviz, the display and the master
  for ((i = ${#child_pids[@]} - 1; i >= 0; i--)); do
    case "${child_names[$i]}" in
      # SIGINT lets ffmpeg finish the file and ROS nodes shut down (rviz ignores SIGTERM; the
      # rosbag wrapper forwards SIGINT to its player but fails on SIGTERM)
      ffmpeg|rviz|robot_state_publisher|rosbag_play) stop_pid "${child_pids[$i]}" INT ;;
      *) stop_pid "${child_pids[$i]}" TERM ;;
    esac
  done
  # a master we did not start gets its /use_sim_time back
  if [ -n "$restore_sim_time" ]; then
    if [ "$restore_sim_time" = unset ]; then
      timeout 10 rosparam delete /use_sim_time >/dev/null 2>&1
    else
      timeout 10 rosparam set /use_sim_time "$restore_sim_time" >/dev/null 2>&1
    fi
  fi
  [ -z "$loaded_description" ] || timeout 10 rosparam delete "$loaded_description" >/dev/null 2>&1
  if [ "$ok" -ne 1 ]; then
    for i in "${!child_names[@]}"; do
      [ -s "$work/${child_names[$i]}.log" ] || continue
      echo "---- last lines of ${child_names[$i]} ----" >&2
      tail -n 15 "$work/${child_names[$i]}.log" >&2
    done
  fi
  rm -rf "$work"
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
trap 'exit 129' HUP

alive() {  # <name>: dies when the child has exited
  local pid
  pid="$(child_pid "$1")" || die "internal: no child named $1"
  kill -0 "$pid" 2>/dev/null || die "$1 exited early (its log is below)"
}

wait_until() {  # <timeout s> <description> <child name> <command...>: polls every 0.2 s
  local timeout="$1" what="$2" child="$3" deadline
  shift 3
  deadline=$(($(date +%s) + timeout))
  until timeout 10 "$@" >/dev/null 2>&1; do
    alive "$child"
    [ "$(date +%s)" -lt "$deadline" ] || die "timed out after ${timeout} s waiting for $what"
    sleep 0.2
  done
}

py() {  # <python code> [args...]: the Debian interpreter with a deadline
  local code="$1"
  shift
  timeout "$TOOL_TIMEOUT" "$PYTHON" -c "$code" "$@"
}

# ---- bag contents -------------------------------------------------------------------------------
# Prints "duration <s>", one "topic <name> <type>" per topic, and "missing <frames>": the links
# of the URDF (but its root) that no TF message of the bag has as child frame, i.e. what
# robot_state_publisher must supply because it did not run during the recording.
bag_facts="$(timeout "$TOOL_TIMEOUT" "$PYTHON" - "$bag" "$urdf" <<'EOF'
import sys
import xml.etree.ElementTree as ET
import rosbag
links = set()
if sys.argv[2]:
    robot = ET.parse(sys.argv[2]).getroot()
    links = {link.get("name") for link in robot.findall("link")}
    links -= {joint.find("parent").get("link") for joint in robot.findall("joint")} - \
             {joint.find("child").get("link") for joint in robot.findall("joint")}
with rosbag.Bag(sys.argv[1]) as bag:
    info = bag.get_type_and_topic_info()
    start, end = bag.get_start_time(), bag.get_end_time()
    print("duration %.3f" % max(end - start, 0.0))
    for topic in sorted(info.topics):
        print("topic %s %s" % (topic, info.topics[topic].msg_type))
    tf_topics = [t for t, v in info.topics.items() if v.msg_type == "tf2_msgs/TFMessage"]
    for i, (_, msg, _) in enumerate(bag.read_messages(topics=tf_topics)):
        links -= {t.child_frame_id.lstrip("/") for t in msg.transforms}
        if not links or i > 20000:
            break
    print("missing %s" % " ".join(sorted(links)))
EOF
)" || die "cannot read bag $bag (rosbag info failed or timed out)"
duration="$(awk '$1 == "duration" { print $2 }' <<<"$bag_facts")"
mapfile -t bag_topics < <(awk '$1 == "topic" { print $2 }' <<<"$bag_facts")
missing_frames="$(awk '$1 == "missing" { $1 = ""; print substr($0, 2) }' <<<"$bag_facts")"
[ ${#bag_topics[@]} -gt 0 ] || die "bag $bag has no topics"
has_topic() { local t; for t in "${bag_topics[@]}"; do [ "$t" = "$1" ] && return 0; done; return 1; }
has_topic /clock && log "note: the recorded /clock is not played; rosbag play --clock publishes its own"
log "bag: ${duration} s, topics: ${bag_topics[*]}"

prefix="${ns:+/$ns}"   # "" or "/ns"

# ---- master -------------------------------------------------------------------------------------
readonly PY_MASTER_UP='import rosgraph, sys; sys.exit(0 if rosgraph.is_master_online() else 1)'

if [ "$own_master" -eq 0 ] && [ -n "${ROS_MASTER_URI:-}" ] && timeout 5 "$PYTHON" -c "$PY_MASTER_UP" 2>/dev/null; then
  log "using the master at $ROS_MASTER_URI"
  others="$(py '
import rosgraph
pubs, _, _ = rosgraph.Master("/record_rviz").getSystemState()
print(" ".join(n for t, nodes in pubs if t == "/clock" for n in nodes))')" ||
    die "cannot query the master at $ROS_MASTER_URI"
  [ -z "$others" ] || die "/clock is already published by $others; a bag cannot be played into a running simulation (use --own-master)"
  restore_sim_time="$(timeout "$TOOL_TIMEOUT" rosparam get /use_sim_time 2>/dev/null)" || restore_sim_time="unset"
else
  [ -n "${ROS_IP:-}${ROS_HOSTNAME:-}" ] || export ROS_HOSTNAME=localhost
  port="$(py 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')" ||
    die "cannot find a free port"
  export ROS_MASTER_URI="http://localhost:$port"
  if command -v rosmaster >/dev/null 2>&1; then
    start_child master rosmaster --core -p "$port"
  else
    start_child master roscore -p "$port"
  fi
  wait_until "$MASTER_TIMEOUT" "the master on port $port" master "$PYTHON" -c "$PY_MASTER_UP"
  log "started a master at $ROS_MASTER_URI"
fi
export ROS_MASTER_URI
timeout "$TOOL_TIMEOUT" rosparam set /use_sim_time true || die "cannot set /use_sim_time"

# ---- robot description and robot_state_publisher ------------------------------------------------
if ! timeout "$TOOL_TIMEOUT" rosparam get "$prefix/robot_description" >/dev/null 2>&1; then
  [ -n "$urdf" ] && [ -f "$urdf" ] || die "no robot description: $prefix/robot_description is not set and no URDF was found (pass --urdf)"
  # set as a string through the master API (rosparam set would parse the XML as YAML)
  py '
import sys, rosgraph
with open(sys.argv[2]) as f:
    rosgraph.Master("/record_rviz").setParam(sys.argv[1], f.read())' "$prefix/robot_description" "$urdf" ||
    die "cannot set $prefix/robot_description"
  log "loaded $urdf as $prefix/robot_description"
  [ -z "$restore_sim_time" ] || loaded_description="$prefix/robot_description"
fi
if [ -n "$missing_frames" ]; then
  rsp="$(command -v robot_state_publisher || true)"
  [ -n "$rsp" ] || for candidate in /usr/lib/robot_state_publisher/robot_state_publisher \
                                   /opt/ros/*/lib/robot_state_publisher/robot_state_publisher; do
    [ -x "$candidate" ] && { rsp="$candidate"; break; }
  done
  [ -n "$rsp" ] || { echo "$PROG: error: required program 'robot_state_publisher' not found (Debian package ros-robot-state-publisher); the bag lacks the TF of $missing_frames" >&2; exit 2; }
  has_topic "$prefix/joint_states" || has_topic /joint_states ||
    log "warning: the bag has no joint_states; the wheels will not be drawn"
  rsp_args=("__name:=record_rviz_state_publisher")
  [ -z "$ns" ] || rsp_args+=("__ns:=$ns" "/tf:=tf" "/tf_static:=tf_static")
  start_child robot_state_publisher "$rsp" "${rsp_args[@]}"
  log "started robot_state_publisher (the bag lacks the TF of $missing_frames)"
fi

# ---- virtual display ------------------------------------------------------------------------------
exec 9>"$work/displayfd"   # Xvfb writes the number of the free display it took here
start_child xvfb Xvfb -displayfd 9 -screen 0 "${size}x24" -nolisten tcp -noreset
exec 9>&-
wait_until "$DISPLAY_TIMEOUT" "Xvfb to open a display" xvfb test -s "$work/displayfd"
DISPLAY=":$(tr -dc '0-9' <"$work/displayfd")"
export DISPLAY
log "Xvfb on $DISPLAY (${size})"
unset WAYLAND_DISPLAY

# ---- rviz ------------------------------------------------------------------------------------------
rviz_args=(-d "$rviz_config" --fullscreen)
[ -z "$ns" ] || rviz_args+=("__ns:=$ns" "/tf:=tf" "/tf_static:=tf_static")
start_child rviz env LIBGL_ALWAYS_SOFTWARE=1 rviz "${rviz_args[@]}"
readonly PY_RVIZ_SUBSCRIBED='
import rosgraph, sys
_, subs, _ = rosgraph.Master("/record_rviz").getSystemState()
sys.exit(0 if any(t == sys.argv[1] and any("rviz" in n for n in nodes) for t, nodes in subs) else 1)'
# rviz (a node named *rviz*) subscribing to the odometry topic: its configuration is loaded
wait_until "$RVIZ_TIMEOUT" "rviz to subscribe to $prefix/odom" rviz "$PYTHON" -c "$PY_RVIZ_SUBSCRIBED" "$prefix/odom"
sleep "$RVIZ_SETTLE"
alive rviz
log "rviz is up"

# ---- playback and recording ----------------------------------------------------------------------
# remaps first (ros::init strips them), then options, the bag and the topics to play: all but a
# recorded /clock, which --clock replaces
play_args=()
played=()
for topic in "${bag_topics[@]}"; do
  [ "$topic" != /clock ] || continue
  played+=("$topic")
  if [ -n "$ns" ]; then
    case "$topic" in
      /rosout|/rosout_agg|"$prefix"/*) ;;
      *) play_args+=("$topic:=$prefix$topic") ;;
    esac
  fi
done
[ ${#played[@]} -gt 0 ] || die "bag $bag holds only /clock"
play_args+=(--clock -q -d "$ADVERTISE_DELAY" -r "$rate" "$bag" --topics "${played[@]}")
play_timeout="$(awk -v d="$duration" -v r="$rate" -v m="$PLAY_MARGIN" -v n="${#played[@]}" -v a="$ADVERTISE_DELAY" \
  'BEGIN { printf "%d", d / r + n * a + m }')"

# Priming, not recorded: the start of the bag is published once, latched, so that rviz has the
# robot's TF and first pose when the video starts (without TF the robot model is drawn white at
# the origin): the clock, every TF, odometry and joint_states message until each such topic has
# been seen and PRIME_EXTRA more seconds (tf2 needs the chain's samples to overlap in time), the
# first message of the other topics; at most PRIME_MAX bag seconds. rosbag play then starts where
# the priming ended: time only runs forwards.
# argv: bag, max window [s], extra [s], connection deadline [s], then bag_topic=published_topic.
# Prints the offset into the bag where the priming ended [s] and the number of messages.
readonly PY_PRIME='
import sys, time
import rosbag, rospy, rosgraph
from rosgraph_msgs.msg import Clock
bag_path, window, extra, wait = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
names = dict(arg.split("=", 1) for arg in sys.argv[5:])
essential_types = ("tf2_msgs/TFMessage", "nav_msgs/Odometry", "sensor_msgs/JointState")
rospy.init_node("record_rviz_primer", anonymous=True, disable_signals=True)
messages = []
with rosbag.Bag(bag_path) as bag:
    start = bag.get_start_time()
    topics = bag.get_type_and_topic_info().topics
    pending = {t for t in names if t in topics and topics[t].msg_type in essential_types}
    seen = set()
    end = start
    limit = start + window
    for topic, msg, stamp in bag.read_messages(topics=list(names)):
        if stamp.to_sec() > limit:
            break
        end = stamp.to_sec()
        if topic in pending:
            pending.discard(topic)
            if not pending:
                limit = min(limit, end + extra)
        if topic not in seen or msg._type in essential_types:
            messages.append((topic, msg))
            seen.add(topic)
clock = rospy.Publisher("/clock", Clock, queue_size=1, latch=True)
publishers = {}
for topic, msg in messages:
    if topic not in publishers:
        publishers[topic] = rospy.Publisher(names[topic], type(msg), queue_size=1000, latch=True)
_, subscribed, _ = rosgraph.Master(rospy.get_name()).getSystemState()
subscribed = {t for t, _ in subscribed}
deadline = time.time() + wait
for pub in [clock] + list(publishers.values()):
    while pub.resolved_name in subscribed and pub.get_num_connections() == 0 and time.time() < deadline:
        time.sleep(0.05)
clock.publish(Clock(clock=rospy.Time.from_sec(end)))
for topic, msg in messages:
    publishers[topic].publish(msg)
time.sleep(1.0)
print("%.6f %d" % (end - start + 1e-6, len(messages)))'

prime_names=()
for topic in "${played[@]}"; do
  case "$topic" in
    /rosout|/rosout_agg|"$prefix"/*) prime_names+=("$topic=$topic") ;;
    *) prime_names+=("$topic=$prefix$topic") ;;
  esac
done
primed="$(py "$PY_PRIME" "$bag" "$PRIME_MAX" "$PRIME_EXTRA" "$PRIME_CONNECT" "${prime_names[@]}")" ||
  die "cannot prime rviz with the start of the bag"
read -r start_offset primed_count <<<"$primed"
log "primed rviz with the first ${start_offset} s of the bag (${primed_count} messages)"
sleep "$PRIME_SETTLE"

codec=(-c:v mpeg4 -q:v 3)
encoders="$(timeout "$TOOL_TIMEOUT" ffmpeg -hide_banner -encoders 2>/dev/null)"  # no pipe: grep -q + pipefail
[[ "$encoders" == *libx264* ]] && codec=(-c:v libx264 -preset veryfast -crf 23)
rm -f "$video" "$screenshot"
start_child ffmpeg ffmpeg -nostdin -hide_banner -loglevel warning -y -f x11grab -draw_mouse 0 \
  -video_size "$size" -framerate "$fps" -i "$DISPLAY" "${codec[@]}" -pix_fmt yuv420p "$video"
sleep 1
alive ffmpeg
log "playing the bag (rate $rate, deadline ${play_timeout} s)"
start_child rosbag_play rosbag play -s "$start_offset" "${play_args[@]}"
play_pid="$(child_pid rosbag_play)"
deadline=$(($(date +%s) + play_timeout))
while kill -0 "$play_pid" 2>/dev/null; do
  [ "$(date +%s)" -lt "$deadline" ] || die "rosbag play did not finish within ${play_timeout} s"
  alive rviz
  alive ffmpeg
  sleep 0.2
done
wait "$play_pid"
play_status=$?
[ "$play_status" -eq 0 ] || die "rosbag play failed (exit $play_status)"
sleep "$hold"
alive rviz
alive ffmpeg

timeout "$TOOL_TIMEOUT" import -display "$DISPLAY" -window root "$screenshot" ||
  die "screenshot with import failed"
stop_pid "$(child_pid ffmpeg)" INT
[ -s "$video" ] || die "ffmpeg wrote no video"
[ -s "$screenshot" ] || die "import wrote no screenshot"
ok=1
echo "$video"
echo "$screenshot"
