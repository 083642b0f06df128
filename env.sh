# Source this file to enter the UAV4PE environment: the venv, the catkin overlay (its devel/bin holds the uav4pe-*
# commands) and a ROS_HOME inside the repo.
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
_uav4pe_enter
unset -f _uav4pe_enter
export ROS_HOME="${ROS_HOME:-$_uav4pe_root/.ros_home}"
# ROS_IP / ROS_HOSTNAME (loopback unless the user set one) and ROS_ETC_DIR (the workspace's ROS core, whose rosout
# listens on loopback) come from uav4pe_environments' environment hook, which setup.bash sources in the devel and
# the install space alike (src/uav4pe_environments/env-hooks/20.uav4pe_network.sh.em).
export MAVLINK20=1
mkdir -p "$ROS_HOME"
unset _uav4pe_root
