# Source me: the ROVI venv, the catkin overlay and a loopback-only ROS environment.
#   source scripts/env.sh
# ROS_MASTER_URI: yours if set before the first source; otherwise a free port on 127.0.0.1 (not 11311, which every
# other ROS graph on the machine uses), chosen once and exported, so roscore/roslaunch and a later rostopic in this
# shell (and its children) agree. Re-sourcing keeps it.
_rovi_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# Read it before the overlay: catkin's 10.roslaunch.sh hook sets http://localhost:11311 when it is unset.
_rovi_master_uri="${ROS_MASTER_URI:-}"
# shellcheck disable=SC1091
source "$_rovi_root/.venv/bin/activate"
# shellcheck disable=SC1091
source "$_rovi_root/catkin_ws/devel/setup.bash"
export ROVI_ROOT="$_rovi_root"
if [[ -z "$_rovi_master_uri" ]]; then
  # A random free port below the ephemeral range: nodes' own ports (bind to port 0) never take it later.
  _rovi_port="$(python - <<'EOF'
import random, socket
low = int(open("/proc/sys/net/ipv4/ip_local_port_range").read().split()[0])
for port in random.sample(range(20000, min(low, 32768)), 200):
    with socket.socket() as sock:
        try:
            sock.bind(("127.0.0.1", port))
        except OSError:
            continue
    print(port)
    break
EOF
)"
  if [[ -n "$_rovi_port" ]]; then
    _rovi_master_uri="http://127.0.0.1:$_rovi_port"
    echo "ROS_MASTER_URI=$_rovi_master_uri (free port; set ROS_MASTER_URI to choose)" >&2
  else
    echo "scripts/env.sh: no free port in 20000-32767 on 127.0.0.1; set ROS_MASTER_URI" >&2
  fi
fi
if [[ -n "$_rovi_master_uri" ]]; then
  export ROS_MASTER_URI="$_rovi_master_uri"
fi
# roslaunch starts its master on ROS_MASTER_URI's port, but a bare roscore always takes 11311: give it the port.
roscore() {
  case " $* " in
    *" -p "*|*" --port"*) command roscore "$@" ;;
    *) _rovi_uri="${ROS_MASTER_URI%/}"; command roscore -p "${_rovi_uri##*:}" "$@"; unset _rovi_uri ;;
  esac
}
# roscpp's TCPROS ports and rospy's servers bind 127.0.0.1 when ROS_IP is a 127.* address (roscpp: Transport's
# only_localhost_allowed_; rospy: rosgraph.network.get_bind_address). ROS_HOSTNAME would take precedence: unset it.
export ROS_IP=127.0.0.1
unset ROS_HOSTNAME
# roscpp's XML-RPC port (xmlrpcpp) binds every interface whatever the environment: the ros_utils shim makes a
# wildcard bind() a loopback one under a loopback ROS_IP (ros_utils/src/loopback_bind.c). Only once it is built.
_rovi_shim="$_rovi_root/catkin_ws/devel/lib/librovi_loopback_bind.so"
if [[ -f "$_rovi_shim" && " ${LD_PRELOAD:-} " != *" $_rovi_shim "* ]]; then
  export LD_PRELOAD="$_rovi_shim${LD_PRELOAD:+ $LD_PRELOAD}"
fi
export PYTHONDONTWRITEBYTECODE=1
# rosbash's shell functions (roscd, rosls, rosed, roscp, rospd, rosd, roscat) and their completion: Debian installs
# them as a bash-completion file, which an interactive shell loads only on the first <Tab> after "roscd"; a ROS
# distribution's setup.bash sources share/rosbash/rosbash. Load them here in either case (bash only).
if [[ -n "${BASH_VERSION:-}" ]] && ! declare -F roscd >/dev/null; then
  for _rovi_rosbash in /usr/share/bash-completion/completions/rosbash /opt/ros/*/share/rosbash/rosbash; do
    if [[ -f "$_rovi_rosbash" ]]; then
      # shellcheck disable=SC1090
      source "$_rovi_rosbash"
      break
    fi
  done
fi
unset _rovi_root _rovi_master_uri _rovi_port _rovi_shim _rovi_rosbash
