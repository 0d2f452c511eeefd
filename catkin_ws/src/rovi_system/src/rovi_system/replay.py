"""replay: re-run pose estimation on the clouds recorded in a bag and compare with the recorded estimates and the
ground truth.

    rosrun rovi_system replay BAG [--out CSV] [--publish]

The bag comes from ``roslaunch rovi_system pick_and_place.launch record:=true`` (or ``pick_and_place --backend ros
--record BAG``): each estimate's world-frame cloud (/pose_estimation/estimation_cloud from the estimator node, or
/pick_and_place/estimation_cloud when the orchestrator ran vision in process), its estimate
(/pick_and_place/pose_estimate) and the true pose (/pick_and_place/ground_truth, evaluation only) are matched in
recording order. With --publish (needs a roscore) the clouds and both
poses are published again on /replay/cloud, /replay/estimate and /replay/recorded_estimate for RViz.
"""
from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np

CLOUD_TOPICS = ("/pose_estimation/estimation_cloud", "/pick_and_place/estimation_cloud")
ESTIMATE_TOPIC = "/pick_and_place/pose_estimate"
TRUTH_TOPIC = "/pick_and_place/ground_truth"


def cloud_from_msg(msg) -> np.ndarray:
    """(N, 3) float32 xyz of a PointCloud2 with float32 x, y, z fields (NaN points dropped)."""
    from sensor_msgs import point_cloud2
    points = np.array(list(point_cloud2.read_points(msg, field_names=("x", "y", "z"), skip_nans=True)),
                      dtype=np.float32)
    return points.reshape(-1, 3)


def read_bag(path):
    """Lists of (stamp_s, cloud (N, 3)), recorded estimate messages and ground-truth world_T_obj, in bag order."""
    import rosbag

    from ros_utils import transforms as tf
    clouds, estimates, truths = [], [], []
    with rosbag.Bag(str(path)) as bag:
        for topic, msg, t in bag.read_messages(topics=[*CLOUD_TOPICS, ESTIMATE_TOPIC, TRUTH_TOPIC]):
            if topic in CLOUD_TOPICS:
                clouds.append((msg.header.stamp.to_sec(), cloud_from_msg(msg), msg))
            elif topic == ESTIMATE_TOPIC:
                estimates.append(msg)
            else:
                truths.append(tf.from_pose_msg(msg.pose))
    return clouds, estimates, truths


def replay(path, estimator=None, publish: bool = False):
    """One dict per recorded cloud: the re-run estimate against the recorded one and the ground truth."""
    from ros_utils import transforms as tf
    from rovi_system.pipeline.config import load_pipeline_config
    from rovi_system.pipeline.perception import RansacEstimator

    clouds, estimates, truths = read_bag(path)
    if not clouds:
        raise ValueError(f"{path}: no {' or '.join(CLOUD_TOPICS)} messages (record with record:=true)")
    config = load_pipeline_config()
    estimator = estimator or RansacEstimator(config.vision, config.vision_retry)
    pubs = _publishers() if publish else None
    rows = []
    for i, (stamp_s, cloud, msg) in enumerate(clouds):
        recorded = estimates[i] if i < len(estimates) else None
        model = recorded.model_name if recorded is not None else "milk"
        new = estimator.estimate_cloud(cloud, model, seed=0)
        truth = truths[i] if i < len(truths) else None
        row = {"index": i, "stamp_s": stamp_s, "points": len(cloud), "found": new.found, "status": new.status.name,
               "x_m": new.x_m if new.found else math.nan, "y_m": new.y_m if new.found else math.nan,
               "yaw_rad": new.yaw_rad, "runtime_s": new.runtime_s,
               "recorded_found": recorded.found if recorded is not None else None,
               "recorded_x_m": recorded.x if recorded is not None else math.nan,
               "recorded_y_m": recorded.y if recorded is not None else math.nan,
               "diff_to_recorded_m": math.hypot(new.x_m - recorded.x, new.y_m - recorded.y)
               if recorded is not None and new.found and recorded.found else math.nan,
               "error_to_truth_m": math.hypot(new.x_m - truth[0, 3], new.y_m - truth[1, 3])
               if truth is not None and new.found else math.nan}
        rows.append(row)
        if pubs is not None:
            _publish(pubs, msg, new, recorded, tf)
    return rows


def _publishers():
    import rospy
    from geometry_msgs.msg import PoseStamped
    from sensor_msgs.msg import PointCloud2
    rospy.init_node("replay", anonymous=True)
    return {"cloud": rospy.Publisher("/replay/cloud", PointCloud2, queue_size=1, latch=True),
            "estimate": rospy.Publisher("/replay/estimate", PoseStamped, queue_size=1, latch=True),
            "recorded": rospy.Publisher("/replay/recorded_estimate", PoseStamped, queue_size=1, latch=True)}


def _publish(pubs, cloud_msg, new, recorded, tf):
    import rospy
    from geometry_msgs.msg import PoseStamped
    pubs["cloud"].publish(cloud_msg)
    if new.found:
        pubs["estimate"].publish(PoseStamped(header=cloud_msg.header, pose=tf.to_pose_msg(new.world_T_obj)))
    if recorded is not None and recorded.found:
        pubs["recorded"].publish(PoseStamped(header=cloud_msg.header, pose=recorded.pose))
    rospy.sleep(1.0)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="replay", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bag", type=Path, help="a bag recorded with pick_and_place.launch record:=true")
    parser.add_argument("--out", type=Path, default=None, help="write the comparison as CSV")
    parser.add_argument("--publish", action="store_true", help="republish clouds and poses for RViz (needs roscore)")
    args = parser.parse_args(argv)
    if not args.bag.is_file():
        print(f"replay: {args.bag}: no such bag", file=sys.stderr)
        return 2
    try:
        rows = replay(args.bag, publish=args.publish)
    except ValueError as error:
        print(f"replay: {error}", file=sys.stderr)
        return 2
    print(f"{'#':>3} {'points':>7} {'found':>5} {'x [m]':>8} {'y [m]':>8} {'vs recorded [mm]':>16} "
          f"{'vs truth [mm]':>13} {'time [s]':>8}")
    for r in rows:
        print(f"{r['index']:>3} {r['points']:>7} {str(r['found']):>5} {r['x_m']:>8.4f} {r['y_m']:>8.4f} "
              f"{1e3 * r['diff_to_recorded_m']:>16.3f} {1e3 * r['error_to_truth_m']:>13.3f} {r['runtime_s']:>8.3f}")
    if args.out:
        with args.out.open("w", newline="") as handle:
            writer = csv.DictWriter(handle, list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    return 0
