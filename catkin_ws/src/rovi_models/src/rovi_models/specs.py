"""The parameters every model and the world are generated from, with their sources.

Numbers come from ../shared/reference/workcell-spec.md (§1 world, §2 sensors); SI units, model
frames z up. Where a number is ours rather than the spec's, the comment says so and why.
"""
from __future__ import annotations

import math

import ur5_description

# --- §1.2 table ------------------------------------------------------------------------------------------------------
# Model frame: centred in xy, z = 0 lies 0.10 below the main top, so the spec's spawn pose
# (0.40, 0.60, 0.64) puts the feet on the ground and the top at world z 0.740.
TABLE = dict(
    length_x=0.80, width_y=1.20, height=0.75,
    spawn_xyz=(0.40, 0.60, 0.64),
    top_z=0.100, plate_thickness=0.010,            # world 0.730-0.740
    pad_thickness=0.010,                            # pads: tops at world z 0.750
    pick_pad_world=((0.000, 0.800), (0.9018, 1.200)),   # x range, y range (world)
    place_pad_world=((0.6006, 0.800), (0.000, 0.2013)),
    pick_rgb=(197, 194, 148), place_rgb=(33, 138, 33),
    # Frame (ours, matching the spec's geometry levels): 40 mm legs on 60 mm feet (world z 0-0.05),
    # rails at world z 0.657-0.673 and 0.707-0.723 between the legs.
    leg_size=0.040, foot_size=0.060, foot_height=0.050, foot_inset=0.010,
    rails_world_z=((0.657, 0.673), (0.707, 0.723)), rail_width=0.020,
    mass=10.0, friction=(10.0, 10.0),
    top_rgba=(0.78, 0.77, 0.74, 1.0), frame_rgba=(0.30, 0.30, 0.32, 1.0),
    cloud_spacing=0.010,
)

# --- §1.4 obstacles (world poses; all static) ------------------------------------------------------------------------
OBSTACLES = (
    ("coffecan1", "coffecan", (0.105778, 0.146090, 0.740000), (0.000015, 0.0, 0.142340)),
    ("mug1", "mug", (0.238709, 0.223757, 0.740674), (-0.012724, -0.016048, 1.954001)),
    ("crate1", "crate", (0.641959, 0.676307, 0.739943), (0.003127, -0.003012, 0.030163)),
)

# --- §1.5 graspable objects and obstacles ------------------------------------------------------------------------------
MILK = dict(
    width_x=0.071, depth_y=0.071, body_height=0.1895, ridge_height=0.2205,   # gable ridge along y
    mass=1.011, com=(0.0, 0.0, 0.10188),
    # Inertia about the COM from the spec (ixx, iyy, izz, ixy, ixz, iyz).
    inertia=(0.0038364, 0.0038256, 0.00083722, 2e-13, 6.1e-12, -9.42e-7),
    friction=(1.0, 1.5), cloud_spacing=0.0015,
    texture_px_per_mm=3.0, texture_size_px=1024,
)

# Bottle: Ø 80 x 198 mm, 0.1 kg. The original's inertia (copied from the mug) was 7-20x too large;
# ours is computed for a thin-walled shell (uniform areal density) on the bottle's outer surface,
# base and cap included. The profile (body, shoulder, neck, cap) is ours; its bounding box is the spec's.
BOTTLE = dict(
    radius=0.040, height=0.198, mass=0.1,
    profile_rz=((0.0, 0.0), (0.040, 0.0), (0.040, 0.125), (0.034, 0.145), (0.022, 0.160), (0.0145, 0.168),
                (0.0145, 0.176), (0.0165, 0.176), (0.0165, 0.198), (0.0, 0.198)),
    cap_from_z=0.176, friction=(3.0, 1.5), cloud_spacing=0.0015,
    body_rgba=(0.55, 0.78, 0.90, 1.0), cap_rgba=(0.10, 0.30, 0.80, 1.0),
)

# Coffee can: Ø 129 x 235 mm, 1.424 kg; mass properties as in the spec (static obstacle).
# The original mesh's bounding box reached x = +0.0739 (an unexplained bump); ours is a plain can.
COFFECAN = dict(
    radius=0.0646, height=0.2351, mass=1.424, com=(0.000513, 0.0, 0.080213),
    inertia=(0.0063688, 0.0064073, 0.0018547, 1.5e-12, -6.48e-5, -3.7e-10),
    rim_height=0.006, rim_inset=0.002, friction=(1.35, 1.5), cloud_spacing=0.002,
    body_rgba=(0.55, 0.20, 0.10, 1.0), lid_rgba=(0.75, 0.75, 0.78, 1.0),
)

# Mug: Ø 95 cylinder (outer radius 0.0473, height 0.1017) with a handle toward +x reaching x = 0.0707.
# The spec's inertia is the same wrong placeholder as the bottle's; ours is computed for a uniform
# ceramic cup (wall 4 mm, base 8 mm) of the spec's mass.
MUG = dict(
    radius=0.0473, height=0.1017, wall=0.004, base=0.008, mass=0.255,
    handle_reach_x=0.0707, handle_z=(0.022, 0.085), handle_thickness=0.010, handle_width_y=0.012,
    friction=(3.0, 1.5), cloud_spacing=0.002, rgba=(0.20, 0.40, 0.70, 1.0),
)

# Crate: open box 0.259 x 0.390 x 0.197 m, 1.0 kg, with 8 mm walls and floor (ours). The spec's
# inertia (0.0417, 0.0567, 0.0683) is a placeholder; ours is computed for uniform walls.
CRATE = dict(
    size=(0.259, 0.390, 0.197), wall=0.008, mass=1.0, friction=(1.0, 1.0), cloud_spacing=0.004,
    rgba=(0.12, 0.30, 0.65, 1.0),
)

# --- graspable models of our own (issue 16): no grasp table names them; their grasps come from their shape ----------
# Package: a closed carton box 55 x 85 x 150 mm (not of square section, so its two grasp widths differ), 0.30 kg
# uniform (a tea or cereal box), carton friction as the milk's.
PACKAGE = dict(
    size=(0.055, 0.085, 0.150), mass=0.30, friction=(1.0, 1.5), cloud_spacing=0.0015,
    rgba=(0.85, 0.42, 0.12, 1.0),
)

# Can: a drink can Ø 66 x 120 mm, 0.35 kg (330 ml filled, uniform solid), aluminium on rubber pads.
CAN = dict(
    radius=0.033, height=0.120, mass=0.35, friction=(0.8, 0.8), cloud_spacing=0.0015,
    body_rgba=(0.78, 0.10, 0.12, 1.0), lid_rgba=(0.78, 0.78, 0.80, 1.0),
)

# --- §2 sensors (world poses of the sensor link: x forward, y left, z up) ----------------------------------------------
# The optical frame (REP 103: z forward, x right, y down) is link * rpy(-pi/2, 0, -pi/2).
LINK_T_OPTICAL_RPY = (-math.pi / 2.0, 0.0, -math.pi / 2.0)

CAMERA = dict(
    xyz=(0.4, 1.0, 1.70), rpy=(0.0, 1.57, -1.570168), type="camera",
    width=640, height=480, hfov=1.2, near=0.02, far=300.0,
    # Gazebo's update_rate was 1000 Hz (an artefact); 30 Hz is a camera's rate. The sim may override.
    rate_hz=30.0, image_noise_stddev=0.0, body=(0.05, 0.06, 0.05),
)
KINECT = dict(
    xyz=(0.4, 1.96, 1.28), rpy=(0.014188, 0.690494, -1.570168), type="depth",
    width=640, height=480, hfov=1.047198, near=0.05, far=3.0, rate_hz=1.0,
    cloud_min=0.5, cloud_max=3.0,
    # Noise is off by default. When on: Gaussian depth noise of depth_noise_stddev [m] and Kinect-like
    # quantisation: depth from disparity d = f b / z rounded to steps of disparity_subpixel px
    # (b = 0.075 m, 1/8 px as in the Kinect v1), i.e. a depth step of z² step / (f b).
    depth_noise_stddev=0.0, depth_quantization=False, disparity_baseline=0.075, disparity_subpixel=0.125,
    image_noise_stddev=0.0, body=(0.07, 0.28, 0.04),
)
STEREO = dict(
    xyz=CAMERA["xyz"], rpy=CAMERA["rpy"], type="multicamera",
    width=800, height=800, hfov=1.0, near=0.02, far=300.0, rate_hz=30.0,
    right_xyz=(0.0, -0.08, 0.0), image_noise_stddev=0.0, body=(0.04, 0.12, 0.03),
)
PROJECTOR = dict(
    xyz=(0.4, 1.0, 1.5), rpy=(0.0, 1.5707, 0.0), type="projector",
    fov=0.8, near=0.1, far=1.5, rate_hz=60.0, always_on=False,
    pattern_px=512, dot_px=2, dot_density=0.12, pattern_rgb=(255, 0, 0),
)

# the robot's base pose in world is the description's default (ur5_description: the one source of it)
ROBOT = dict(name="ur5", xyz=ur5_description.DEFAULT_BASE_XYZ, rpy=(0.0, 0.0, ur5_description.DEFAULT_BASE_YAW),
             description="ur5_description")

WORLD = dict(
    name="workcell", gravity=(0.0, 0.0, -9.80665), time_step=0.001, real_time_factor=1.0,
    ambient=(0.4, 0.4, 0.4, 1.0), background=(0.7, 0.7, 0.7, 1.0),
)


def focal_length_px(width_px: int, hfov_rad: float) -> float:
    """f = (w / 2) / tan(hfov / 2): the pinhole focal length in pixels (square pixels)."""
    return 0.5 * width_px / math.tan(0.5 * hfov_rad)
