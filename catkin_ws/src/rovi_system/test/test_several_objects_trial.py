"""Issue 16's acceptance on the in-process workcell: the milk, the bottle and a third object on the pick pad, either
the package (a new model, its grasps from its shape) or a mug (a model outside the library); identification labels
every one right at sigma 0 (the mug "unknown"), and ``--object bottle`` moves
only the bottle (each other object <= 2 mm, from the ground truth): one trial through the experiment's own path
(configure, the campaign's trial, trials.csv). ``--task clear``'s slots on the place pad (its whole run is not a test
yet: a later pick is often infeasible beside the object placed first, see the branch's report)."""
import csv
from pathlib import Path

import pytest

from rovi_system.experiments import pick_and_place as pp
from rovi_system.pipeline.clear_task import NoRoom, place_slots

PACKAGE = Path(__file__).resolve().parents[1]
THREE = str(PACKAGE / "scenarios" / "three_objects.yaml")
THREE_WITH_PACKAGE = str(PACKAGE / "scenarios" / "three_objects_package.yaml")


def run(tmp_path, *extra, scenario=THREE):
    out = tmp_path / "out"
    assert pp.main(["--scenario", scenario, "--trials", "1", "--seed", "3", "--out", str(out), *extra]) == 0
    [row] = list(csv.DictReader(open(out / "trials.csv")))
    return row


@pytest.mark.parametrize("scenario, third", [(THREE_WITH_PACKAGE, "package>package"), (THREE, "unknown>unknown")])
def test_object_bottle_moves_only_the_bottle(tmp_path, scenario, third):
    row = run(tmp_path, "--object", "bottle", scenario=scenario)
    assert row["target"] == "bottle1" and row["objects"] == "3"
    assert sorted(row["identification"].split(";")) == sorted(["bottle>bottle", "milk>milk", third])
    assert row["success"] == "1", row["message"]
    assert float(row["others_max_disturbance_mm"]) <= 2.0 and row["others_disturbed"] == ""
    assert row["contacts"] == "0", row["contact_detail"]


@pytest.mark.parametrize("along", ["x", "y"])
def test_place_slots_lie_side_by_side_on_the_place_pad(along):
    import itertools
    radii = [0.0502, 0.04]                       # the milk's and the bottle's bounding circles
    slots = place_slots(radii, gap_m=0.012, along=along)
    (x0, y0), (x1, y1) = slots
    assert abs((x0 - x1) if along == "y" else (y0 - y1)) < 1e-9
    for (a, ra), (b, rb) in itertools.combinations(zip(slots, radii), 2):
        assert ((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2) ** 0.5 >= ra + rb + 0.012 - 1e-9
    for (x, y), r in zip(slots, radii):
        assert 0.6006 <= x - r + 1e-9 and x + r <= 0.80 + 1e-9 and -1e-9 <= y - r and y + r <= 0.2013 + 1e-9
    three = place_slots([0.045, 0.045, 0.04], along=along)     # a second row when the first is full
    assert len({round(p[1] if along == "x" else p[0], 6) for p in three}) == 2
    with pytest.raises(NoRoom):
        place_slots([0.06] * 5, along=along)
