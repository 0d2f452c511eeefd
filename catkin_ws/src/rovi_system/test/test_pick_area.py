"""experiments/pick_area: the grid over the whole pick pad per object (footprint on the pad, one symmetry period of
yaws), the summary's shares (synthetic rows), and a --quick run per object through the pipeline's task plan."""
import json
import math
from types import SimpleNamespace

import pytest

from rovi_system.experiments import pick_area as pa
from rovi_system.pipeline.status import Fallback, Feasibility
from rovi_system.scenario import PICK_AREA_XY


def test_the_grid_covers_the_pad_where_each_object_stands_on_it():
    config = pa.PickAreaConfig()
    for model, inset in (("milk", 0.0355), ("bottle", 0.04)):
        xs, ys = pa.grid_xy(config, model)
        assert xs.min() >= PICK_AREA_XY[0] + inset - 1e-9 and xs.max() <= PICK_AREA_XY[1] - inset + 1e-9
        assert ys.min() >= PICK_AREA_XY[2] + inset - 1e-9 and ys.max() <= PICK_AREA_XY[3] - inset + 1e-9
        assert xs.max() - xs.min() > 0.65 and ys.max() - ys.min() > 0.15     # the whole pad, not a strip
        assert all(pa.on_pad(model, float(x), float(y), 0.0) for x in xs for y in ys)


def test_on_pad_checks_the_footprint_at_its_yaw():
    x = PICK_AREA_XY[0] + 0.036
    assert pa.on_pad("milk", x, 1.05, 0.0)
    assert not pa.on_pad("milk", x, 1.05, math.radians(45.0))      # the corner sticks out
    assert pa.on_pad("bottle", PICK_AREA_XY[0] + 0.041, 1.05, 1.0)
    assert not pa.on_pad("milk", 0.40, PICK_AREA_XY[3], 0.0)


def test_yaws_span_one_symmetry_period():
    config = pa.PickAreaConfig(yaw_step_deg=22.5)
    assert list(pa.yaws_deg(SimpleNamespace(symmetry_order=4), config)) == [0.0, 22.5, 45.0, 67.5]
    assert list(pa.yaws_deg(SimpleNamespace(symmetry_order=0), config)) == [0.0]     # the bottle
    assert list(pa.yaws_deg(SimpleNamespace(symmetry_order=4), pa.PickAreaConfig(quick=True))) == [0.0]


def test_bad_grids_and_objects_are_refused():
    with pytest.raises(ValueError, match="step_m"):
        pa.PickAreaConfig(step_m=(0.05, 0.0)).validate()
    with pytest.raises(ValueError, match="yaw_step_deg"):
        pa.PickAreaConfig(yaw_step_deg=0.0).validate()
    with pytest.raises(ValueError, match="no grasp for object 'mug'"):
        pa.plan(pa.PickAreaConfig(objects=["mug"]), SimpleNamespace())


def _row(x, y, feasible, fallback="", code="FEASIBLE", reason=""):
    return {"trial": "0", "object": "milk", "x_m": str(x), "y_m": str(y), "yaw_deg": "0.0",
            "feasible": "1" if feasible else "0", "code": code, "fallback": fallback, "carry_kind": "",
            "planning_wall_s": "0.5", "reason": reason}


def test_summary_shares_per_fallback_and_the_infeasible_points():
    rows = [_row(0.1, 1.0, True), _row(0.1, 1.1, True, "other_grasp_face"),
            _row(0.6, 1.0, True, "other_grasp_face;roll_over_carry"),
            _row(0.6, 1.1, False, code="LIFT_FAILED", reason="lift: the line collides")]
    s = pa.summarize_object(rows)
    assert s["points"] == 4 and s["feasible"] == 3 and s["share_feasible"] == pytest.approx(0.75)
    assert s["feasible_per_fallback"] == {"none": 1, "other_grasp_face": 2, "roll_over_carry": 1}
    assert s["share_of_feasible_per_fallback"]["other_grasp_face"] == pytest.approx(2 / 3)
    assert s["infeasible_by_code"] == {"LIFT_FAILED": 1}
    assert s["share_feasible_per_x"] == {"0.100": 1.0, "0.600": 0.5}
    assert s["infeasible_points"] == [{"x_m": 0.6, "y_m": 1.1, "yaw_deg": 0.0, "code": "LIFT_FAILED",
                                       "reason": "lift: the line collides"}]
    assert pa._cell_strategy(rows[2:]) in ("roll_over_carry", "infeasible")


@pytest.mark.parametrize("model", ["milk", "bottle"])
def test_quick_map_of_one_object(tmp_path, model):
    out = tmp_path / model
    assert pa.main(["--out", str(out), "--quick", "--object", model, "--no-progress", "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["objects"] == [model] and summary["pick_area_xy_m"] == list(PICK_AREA_XY)
    s = summary["per_object"][model]
    assert s["points"] == 3 and 0 <= s["feasible"] <= 3
    rows = [r for r in pa.runner.read_rows(out / "trials.csv")]
    assert {r["object"] for r in rows} == {model} and len(rows) == 3
    fallback_names = {f.value for f in Fallback}
    for r in rows:
        assert r["code"] in Feasibility.__members__
        assert (r["feasible"] == "1") == (r["code"] == "FEASIBLE") and (r["reason"] == "") == (r["feasible"] == "1")
        assert set(filter(None, r["fallback"].split(";"))) <= fallback_names
    assert json.loads((out / f"summary_{model}.json").read_text())["object"] == model
    assert (out / f"pick_area_{model}.png").stat().st_size > 1000
