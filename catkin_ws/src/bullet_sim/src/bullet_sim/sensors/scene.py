"""A primitive stand-in for the workcell (boxes and cylinders at the spec §1 poses) for sensor tests and timings.

The real models come from ``models/`` through ``rovi_models``; this scene only needs pybullet, so the sensor tests
run without them. Every body is static (mass 0).
"""

from typing import Dict, Sequence

import pybullet

TABLE_TOP_Z_M = 0.740
PAD_TOP_Z_M = 0.750
MILK_SIZE_M = (0.071, 0.071, 0.2205)


def add_box(client_id: int, size_m: Sequence[float], centre_m: Sequence[float], yaw_rad: float = 0.0,
            rgba=(0.8, 0.8, 0.8, 1.0)) -> int:
    """A static box of full extents ``size_m`` centred at ``centre_m`` (world), rotated by ``yaw_rad`` about z."""
    half = [0.5 * s for s in size_m]
    col = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half, physicsClientId=client_id)
    vis = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=list(rgba),
                                     physicsClientId=client_id)
    return pybullet.createMultiBody(0.0, col, vis, list(centre_m), pybullet.getQuaternionFromEuler([0, 0, yaw_rad]),
                                    physicsClientId=client_id)


def add_cylinder(client_id: int, radius_m: float, height_m: float, base_m: Sequence[float],
                 rgba=(0.6, 0.6, 0.6, 1.0)) -> int:
    """A static upright cylinder standing on ``base_m`` (world)."""
    col = pybullet.createCollisionShape(pybullet.GEOM_CYLINDER, radius=radius_m, height=height_m,
                                        physicsClientId=client_id)
    vis = pybullet.createVisualShape(pybullet.GEOM_CYLINDER, radius=radius_m, length=height_m, rgbaColor=list(rgba),
                                     physicsClientId=client_id)
    centre = [base_m[0], base_m[1], base_m[2] + 0.5 * height_m]
    return pybullet.createMultiBody(0.0, col, vis, centre, physicsClientId=client_id)


def add_milk_box(client_id: int, x_m: float = 0.4, y_m: float = 1.0, yaw_rad: float = 0.3,
                 base_z_m: float = PAD_TOP_Z_M) -> int:
    """The milk carton as a 71 x 71 x 220.5 mm box standing on ``base_z_m``."""
    return add_box(client_id, MILK_SIZE_M, (x_m, y_m, base_z_m + 0.5 * MILK_SIZE_M[2]), yaw_rad,
                   (0.92, 0.92, 0.98, 1.0))


def load_primitive_workcell(client_id: int, milk: bool = True, obstacles: bool = True) -> Dict[str, int]:
    """Floor, table (top z 0.74) with the pick and place pads (top z 0.75), the milk at (0.4, 1.0) and the three
    obstacles of spec §1.4 as primitives. Returns body ids by name."""
    ids = {
        "ground_plane": add_box(client_id, (6.0, 6.0, 0.01), (0.4, 0.6, -0.005), rgba=(0.5, 0.5, 0.5, 1.0)),
        "table": add_box(client_id, (0.8, 1.2, 0.1), (0.4, 0.6, TABLE_TOP_Z_M - 0.05), rgba=(0.75, 0.7, 0.6, 1.0)),
        "pick_pad": add_box(client_id, (0.8, 1.2 - 0.9018, 0.01), (0.4, (1.2 + 0.9018) / 2, PAD_TOP_Z_M - 0.005),
                            rgba=(197 / 255, 194 / 255, 148 / 255, 1.0)),
        "place_pad": add_box(client_id, (0.8 - 0.6006, 0.2013, 0.01), ((0.8 + 0.6006) / 2, 0.2013 / 2,
                                                                        PAD_TOP_Z_M - 0.005),
                             rgba=(33 / 255, 138 / 255, 33 / 255, 1.0)),
    }
    if milk:
        ids["milk"] = add_milk_box(client_id)
    if obstacles:
        ids["coffecan1"] = add_cylinder(client_id, 0.0646, 0.2351, (0.105778, 0.146090, 0.74), (0.7, 0.2, 0.1, 1))
        ids["mug1"] = add_cylinder(client_id, 0.0473, 0.1017, (0.238709, 0.223757, 0.740674), (0.9, 0.9, 0.2, 1))
        ids["crate1"] = add_box(client_id, (0.259, 0.390, 0.197), (0.641959, 0.676307, 0.739943 + 0.0985),
                                0.030163, (0.3, 0.3, 0.8, 1))
    return ids
