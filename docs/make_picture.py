#!/usr/bin/env python3
"""Render docs/workcell.png, the README's picture: the workcell with the milk on the pick pad and the arm at home.

    python docs/make_picture.py [--out docs/workcell.png]
"""
import argparse
from pathlib import Path

import numpy as np


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default=str(Path(__file__).with_name("workcell.png")))
    args = parser.parse_args()

    from PIL import Image

    from bullet_sim.sensors import Intrinsics, PinholeCamera, render
    from bullet_sim.simulator import load_workcell
    from ros_utils import transforms as tf
    from rovi_system.pipeline.video import look_at

    sim = load_workcell()
    sim.spawn_model("milk1", "milk", tf.make_transform((0.40, 1.05, 0.75), rpy=(0.0, 0.0, 0.3)))
    sim.step(200)
    camera = PinholeCamera(Intrinsics.from_hfov(960, 640, 0.9), look_at((1.75, -0.15, 1.65), (0.40, 0.62, 0.90)),
                           0.05, 10.0)
    rgb = render(sim.client_id, camera, with_depth=False).rgb
    Image.fromarray(np.ascontiguousarray(rgb)).save(args.out)
    sim.close()
    print(args.out)


if __name__ == "__main__":
    main()
