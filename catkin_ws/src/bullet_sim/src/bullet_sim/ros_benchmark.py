"""The node part of the simulator benchmark (imports rospy; used by ``rosrun bullet_sim benchmark``)."""
import signal
import subprocess
import time
import xmlrpc.client
from pathlib import Path

import rosgraph
import rospy
from rosgraph_msgs.msg import Clock

from ros_utils.testing import LoopbackRoscore, stop_process_tree


def node_rtf(measure_s):
    """Real-time factor of ``workcell.launch real_time_factor:=0`` (with sensors) over ``measure_s`` wall seconds,
    and the node's RSS; a private roscore is started for it."""
    with LoopbackRoscore():
        proc = subprocess.Popen(["roslaunch", "rovi_system", "workcell.launch", "real_time_factor:=0",
                                 "sensors:=true"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True)
        try:
            rospy.init_node("bullet_sim_benchmark", disable_signals=True)
            samples = []
            sub = rospy.Subscriber("/clock", Clock, lambda m: samples.append((time.monotonic(), m.clock.to_sec())))
            deadline = time.monotonic() + 60.0
            while not samples and time.monotonic() < deadline:
                time.sleep(0.1)
            time.sleep(1.0)
            n0 = len(samples)
            time.sleep(measure_s)
            sub.unregister()
            window = samples[n0:]
            rtf = (window[-1][1] - window[0][1]) / (window[-1][0] - window[0][0]) if len(window) > 1 else 0.0
            master = rosgraph.Master("/bullet_sim_benchmark")
            pid = xmlrpc.client.ServerProxy(master.lookupNode("/bullet_sim")).getPid("/bench")[2]
            rss_kb = int([ln for ln in Path(f"/proc/{pid}/status").read_text().splitlines()
                          if ln.startswith("VmRSS")][0].split()[1])
            return {"real_time_factor": rtf, "rss_mb": rss_kb / 1024.0, "clock_messages": len(window)}
        finally:        # roslaunch setsid's its nodes: end the whole tree (SIGINT first: roslaunch stops them)
            stop_process_tree(proc, first_signal=signal.SIGINT)
