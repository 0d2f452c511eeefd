# Source me: the ROVI venv, the catkin overlay and a loopback-only ROS environment.
#   source scripts/env.sh
_rovi_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$_rovi_root/.venv/bin/activate"
# shellcheck disable=SC1091
source "$_rovi_root/catkin_ws/devel/setup.bash"
export ROVI_ROOT="$_rovi_root"
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://127.0.0.1:11311}"
export ROS_IP=127.0.0.1
unset ROS_HOSTNAME
export PYTHONDONTWRITEBYTECODE=1
unset _rovi_root
