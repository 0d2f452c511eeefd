"""rovi_system.pipeline.trial_row: one TrialResult as a row of trials.csv, the failure's code beside its message."""
import math
from types import SimpleNamespace

import numpy as np

from rovi_system.pipeline import trial_row as tr


def _result(**changes):
    world_T_obj = np.eye(4)
    world_T_obj[:3, 3] = (0.7, 0.1, 0.75)
    estimate = SimpleNamespace(found=True, x_m=0.4001, y_m=1.05, yaw_rad=0.01, fitness=0.9)
    result = SimpleNamespace(
        trial=3, success=False, failed_phase="plan_pick", message="no plan\nafter 3 attempts", estimator="ransac",
        estimate=estimate, final_world_T_obj=world_T_obj, xy_error_m=math.nan, tilt_rad=0.001,
        estimate_xy_error_m=0.0001, estimate_yaw_error_rad=0.002, grasp_width_m=0.07, max_tracking_error_rad=0.01,
        contacts=[SimpleNamespace(robot_link="wrist_3_link", model="crate1")] * 2, contact_count=2,
        phases=[SimpleNamespace(phase="reset", wall_s=0.5, wall_by_category_s={"sim_step": 0.25}),
                SimpleNamespace(phase="plan_pick", wall_s=1.0, wall_by_category_s={"planning": 0.75}),
                SimpleNamespace(phase="plan_pick", wall_s=2.0, wall_by_category_s={"planning": 1.5, "render": 0.25})],
        wall_s=4.0, sim_s=3.0, failed_reason="TIMEOUT")
    for key, value in changes.items():
        setattr(result, key, value)
    return result


def test_columns_hold_the_failure_code_beside_the_phase_and_message():
    columns = list(tr.COLUMNS)
    assert columns.index("failed_reason") == columns.index("failed_phase") + 1
    assert columns.index("message") == columns.index("failed_reason") + 1
    assert len(set(columns)) == len(columns) and "t_reset_s" in columns


def test_row_values_are_formatted_by_name():
    scene = SimpleNamespace(world_T_obj=np.eye(4))
    row = tr.trial_row("pick_location_1", _result(), scene)
    assert set(row) <= set(tr.COLUMNS)
    assert row["failed_reason"] == "TIMEOUT" and row["failed_phase"] == "plan_pick"
    assert row["message"] == "no plan after 3 attempts"           # one CSV line
    assert row["success"] == "0" and row["est_found"] == "1" and row["xy_error_m"] == ""   # NaN: not measured
    assert row["final_x_m"] == "0.7" and row["contacts"] == "2" and row["contact_detail"] == "wrist_3_link-crate1"
    assert row["t_plan_pick_s"] == "3" and row["t_reset_s"] == "0.5"   # retries of a phase add up
    assert all(isinstance(v, str) for v in row.values())


def test_results_without_an_estimate_leave_its_cells_empty():
    result = _result(estimate=None, final_world_T_obj=None, failed_reason="ESTIMATE_NOT_FOUND:not_found")
    row = tr.trial_row("s", result, SimpleNamespace(world_T_obj=None))
    assert row["failed_reason"] == "ESTIMATE_NOT_FOUND:not_found"
    assert row["est_found"] == "" and row["pick_x_m"] == "" and row["final_x_m"] == ""


def test_format_cell():
    assert tr._fmt(None) == "" and tr._fmt(float("inf")) == "" and tr._fmt(np.bool_(True)) == "1"
    assert tr._fmt(1.23456789) == "1.23457" and tr._fmt(7) == "7" and tr.format_cell is tr._fmt


def test_infeasible_and_fallback_columns_come_from_the_result():
    columns = list(tr.COLUMNS)
    assert columns.index("infeasible") == columns.index("message") + 1
    assert columns.index("fallback") == columns.index("infeasible") + 1
    scene = SimpleNamespace(world_T_obj=np.eye(4))
    row = tr.trial_row("s", _result(infeasible=True, fallback="", failed_phase="compute_grasp",
                                    failed_reason="INFEASIBLE:NO_GRASP"), scene)
    assert row["infeasible"] == "1" and row["fallback"] == "" and row["failed_reason"] == "INFEASIBLE:NO_GRASP"
    row = tr.trial_row("s", _result(success=True, failed_reason="", fallback="other_grasp_face;higher_lift"), scene)
    assert row["infeasible"] == "0" and row["fallback"] == "other_grasp_face;higher_lift"


def test_results_from_before_the_infeasible_fields_give_feasible_first_choice_rows():
    result = _result()          # a SimpleNamespace without .infeasible and .fallback
    assert not hasattr(result, "infeasible") and not hasattr(result, "fallback")
    row = tr.trial_row("s", result, SimpleNamespace(world_T_obj=np.eye(4)))
    assert row["infeasible"] == "0" and row["fallback"] == ""


def test_the_wall_split_adds_up_to_the_phases_and_reads_back():
    row = tr.trial_row("s", _result(), SimpleNamespace(world_T_obj=np.eye(4)))
    assert row["wall_sim_step_s"] == "0.25" and row["wall_planning_s"] == "2.25" and row["wall_render_s"] == "0.25"
    assert row["wall_vision_s"] == "0" and row["wall_other_s"] == "0.75"          # 3.5 s of phases in all
    split = tr.parse_wall_by_phase(row["wall_by_phase"])
    assert split["plan_pick"] == {"planning": 2.25, "other": 0.5, "render": 0.25}   # the retry summed
    assert split["reset"] == {"sim_step": 0.25, "other": 0.25}
    assert tr.parse_wall_by_phase("") == {}
