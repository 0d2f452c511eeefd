"""Reference numbers for the tests of the generated models, shared by rovi_models/test and the pybullet checks
in bullet_sim/test: the spec's bounding boxes (workcell-spec §1.2, §1.5) and the model names they expect.

They are written down here from the spec, apart from the generator's inputs (specs.py), so that a test compares
the generated files with the spec rather than with what the generator was told.
"""

# Bounding boxes of the spec (workcell-spec §1.2, §1.5), model frame: (min xyz, max xyz).
SPEC_BBOX = {
    "table": ((-0.40, -0.60, -0.64), (0.40, 0.60, 0.11)),
    "milk": ((-0.0355, -0.0355, 0.0), (0.0355, 0.0355, 0.2205)),
    "bottle": ((-0.0401, -0.0401, 0.0), (0.0401, 0.0401, 0.1976)),
    "mug": ((-0.0473, -0.0473, 0.0003), (0.0707, 0.0473, 0.1017)),
    "coffecan": ((-0.0646, -0.0646, 0.0), (0.0646, 0.0646, 0.2351)),   # the original's +x bump (0.0739) is not modelled
    "crate": ((-0.1295, -0.1945, -0.0003), (0.1295, 0.1959, 0.1963)),
    # ours (issue 16), not the spec's: the brief's package and can
    "package": ((-0.0275, -0.0425, 0.0), (0.0275, 0.0425, 0.150)),
    "can": ((-0.033, -0.033, 0.0), (0.033, 0.033, 0.120)),
}
OBJECTS = tuple(SPEC_BBOX)
SENSORS = ("camera", "kinect", "stereo_camera", "projector")
