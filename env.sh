# Source this file to enter the UAV4PE environment: the venv, the catkin overlay and a ROS_HOME inside the repo.
#   source env.sh
_uav4pe_root=$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")" && pwd)
if [ ! -f "$_uav4pe_root/.venv/bin/activate" ] || [ ! -f "$_uav4pe_root/devel/setup.bash" ]; then
  echo "env.sh: the workspace is not set up; run $_uav4pe_root/setup.sh first" >&2
  unset _uav4pe_root
  return 1 2>/dev/null || exit 1
fi
# Sourced from inside a function called without arguments, so that the caller's arguments (./uav4pe sim --help,
# ./test.sh -k x) never reach catkin's setup script, which would parse them as its own options.
_uav4pe_enter() {
  source "$_uav4pe_root/.venv/bin/activate"
  source "$_uav4pe_root/devel/setup.bash"
}
_uav4pe_user_etc="${ROS_ETC_DIR:-}"   # before catkin's environment hooks set it to the system's /etc/ros
_uav4pe_enter
unset -f _uav4pe_enter
export ROS_HOME="${ROS_HOME:-$_uav4pe_root/.ros_home}"
# Loopback unless the user chose an address (either variable): every node listens on 127.0.0.1 only, and the
# workspace's ROS core (ROS_ETC_DIR) runs a rosout that does too (Debian's C++ rosout listens on all interfaces).
if [ -z "${ROS_IP:-}" ] && [ -z "${ROS_HOSTNAME:-}" ]; then
  export ROS_IP=127.0.0.1 ROS_HOSTNAME=127.0.0.1
fi
case "$_uav4pe_user_etc" in ""|/etc/ros|/etc/ros/|//etc/ros) _uav4pe_user_etc="$_uav4pe_root/src/uav4pe_environments/ros_etc" ;; esac
export ROS_ETC_DIR="$_uav4pe_user_etc"   # a folder of the user's own is kept
unset _uav4pe_user_etc
export MAVLINK20=1
case ":$PATH:" in *":$_uav4pe_root/bin:"*) ;; *) export PATH="$_uav4pe_root/bin:$PATH" ;; esac
mkdir -p "$ROS_HOME"
unset _uav4pe_root
