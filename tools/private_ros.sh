# Sourced by our scripts (demo, tests, bench): they run on a ROS master of their own that no other
# host can reach, and never join the master at the user's ROS_MASTER_URI unless asked to.
#
#   source tools/private_ros.sh
#   private_ros "$0" "$@"     # at the top of a script, before anything starts a ROS process
#
# private_ros re-executes the script in a network namespace of its own (`unshare --net` as root,
# `unshare --map-root-user --net` otherwise), where only a loopback interface exists: its master,
# every node's XML-RPC and TCPROS servers are unreachable from any other host, and nothing of the
# user's ROS system (a roscore, a robot, an rviz on this machine) can reach them or be reached.
# Where no namespace can be made (a kernel or a container that forbids it) it falls back to a
# master on 127.0.0.1 with ROS_IP=127.0.0.1 and says so: the master and the TCPROS servers then
# listen on loopback only, but roscpp's XML-RPC servers still listen on every interface.
# Either way ROS_MASTER_URI is set to a free port on 127.0.0.1; the script starts that master
# itself (roslaunch does when none runs there) and DIFFBOT_PRIVATE_ROS says which mode holds
# (netns or loopback).
#
# DIFFBOT_USE_MASTER=1 skips all this: the script then joins the master at ROS_MASTER_URI as it is,
# and its launch files set /use_sim_time there, publish /clock into that system and leave their
# parameters behind (see docs/SECURITY.md).

private_ros() {
  if [ "${DIFFBOT_USE_MASTER:-0}" = 1 ]; then
    echo "private_ros: DIFFBOT_USE_MASTER=1: joining the master at ${ROS_MASTER_URI:-http://localhost:11311}" >&2
    return 0
  fi
  if [ -z "${DIFFBOT_PRIVATE_ROS:-}" ]; then
    local script="$1"
    shift
    local flags=()
    if [ "$(id -u)" -eq 0 ] && unshare --net true 2>/dev/null; then
      flags=(--net)
    elif unshare --map-root-user --net true 2>/dev/null; then
      flags=(--map-root-user --net)
    fi
    if [ ${#flags[@]} -gt 0 ]; then
      # The new namespace's loopback starts down; `ip` lives in /usr/sbin or /sbin.
      exec env DIFFBOT_PRIVATE_ROS=netns unshare "${flags[@]}" -- /bin/bash -c \
        'PATH="/usr/sbin:/sbin:$PATH" ip link set lo up || exit 125; exec "$@"' private_ros "$script" "$@"
    fi
    echo "private_ros: cannot make a network namespace here; falling back to a master on 127.0.0.1" \
      "(roscpp's XML-RPC servers still listen on every interface)" >&2
    export DIFFBOT_PRIVATE_ROS=loopback
  fi
  local port
  port="$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
  export ROS_MASTER_URI="http://127.0.0.1:$port"
  export ROS_IP=127.0.0.1
  unset ROS_HOSTNAME
}
