#!/usr/bin/env bash
# Installs the Debian packages the workspace needs (only the missing ones) and builds the
# catkin workspace out of the source tree, in build/ws (git-ignored).
#   tools/setup.sh            install + build
#   SKIP_INSTALL=1 tools/setup.sh   build only
#   DIFFBOT_SKIP_BUILD=1 tools/setup.sh   install only (make deps)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# ROS 1 on Debian is Python 3 of /usr/bin; a python3 earlier on PATH (pyenv, venv) lacks rospy,
# and ROS tools started with "#!/usr/bin/env python3" (rostopic, hztest, ...) would pick it.
export PATH="/usr/bin:/bin:$PATH"
ws="${DIFFBOT_WS:-$root/build/ws}"
read -r -a packages <<<"${DIFFBOT_PACKAGES:-diffbot_msgs diffbot_description diffbot_testing diffbot_sim diffbot_control diffbot_identification diffbot_experiments diffbot_bringup}"

install_missing() {
  if [ -n "${ROS_DISTRO:-}" ] && command -v catkin_make >/dev/null 2>&1; then
    echo "setup: a ROS installation ($ROS_DISTRO) is already sourced; skipping apt-get"
    return
  fi
  local wanted missing=()
  mapfile -t wanted < <(grep -v '^[[:space:]]*#' "$root/tools/debian-packages.txt" | awk 'NF {print $1}')
  for p in "${wanted[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "setup: all ${#wanted[@]} Debian packages present"
    return
  fi
  echo "setup: installing ${#missing[@]} missing Debian packages: ${missing[*]}"
  local sudo=()
  [ "$(id -u)" -eq 0 ] || sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {
  mkdir -p "$ws/src"
  find "$ws/src" -maxdepth 1 -type l -delete
  for p in "${packages[@]}"; do
    [ -d "$root/$p" ] || continue
    ln -sfn "$root/$p" "$ws/src/$p"
  done
  local jobs
  jobs="$(nproc)"
  # The Debian interpreter has catkin_pkg and rospy; a python3 earlier on PATH may not.
  catkin_make -C "$ws" -j"$jobs" \
    -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
    -DCMAKE_BUILD_TYPE=Release \
    -DCATKIN_ENABLE_TESTING="${CATKIN_ENABLE_TESTING:-ON}" \
    "$@" >"$ws/build.log" 2>&1 || { tail -n 60 "$ws/build.log"; echo "setup: build failed (full log: $ws/build.log)"; exit 1; }
  echo "setup: built $ws (log: $ws/build.log)"
}

[ "${SKIP_INSTALL:-0}" = 1 ] || install_missing
[ "${DIFFBOT_SKIP_BUILD:-0}" = 1 ] || build "$@"
