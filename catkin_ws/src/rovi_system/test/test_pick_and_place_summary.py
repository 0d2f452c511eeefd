"""experiments/pick_and_place_summary: infeasible trials counted apart (the rate and its Wilson interval over the
feasible ones, each infeasible trial listed), fallbacks counted, old trials.csv files without those columns."""
import math

import pytest

from rovi_system.experiments import pick_and_place_summary as pps
from rovi_system.pipeline.trial_row import COLUMNS
from rovi_system.stats import wilson_interval


def _row(trial, success=True, infeasible=False, fallback="", scenario="s", phase="", reason="", wall_s=5.0,
         x=0.4, y=1.05, yaw=0.0, message=""):
    row = {c: "" for c in COLUMNS}
    row.update(scenario=scenario, trial=str(trial), success="1" if success else "0",
               infeasible="1" if infeasible else "0", fallback=fallback, failed_phase=phase, failed_reason=reason,
               message=message, pick_x_m=str(x), pick_y_m=str(y), pick_yaw_rad=str(yaw), contacts="0",
               wall_s=str(wall_s), xy_error_m="0.002" if success else "", rss_mb="100")
    return row


def _campaign():
    return [_row(0), _row(1, fallback="other_grasp_face", wall_s=8.0),
            _row(2, fallback="other_grasp_face;higher_lift", wall_s=9.5),
            _row(3, success=False, phase="plan_place", reason="PLAN_FAILED:TIMEOUT"),
            _row(4, success=False, infeasible=True, phase="compute_grasp", reason="INFEASIBLE:NO_GRASP",
                 message="8 IK solutions, none collision-free", x=0.733, y=1.0, yaw=0.5, wall_s=0.4)]


def test_infeasible_trials_are_counted_apart_from_the_rate():
    s = pps.summarize_rows(_campaign())
    assert s["trials"] == 5 and s["feasible_trials"] == 4 and s["infeasible"] == 1
    assert s["successes"] == 3 and s["success_rate"] == pytest.approx(0.75)
    assert s["wilson95"] == pytest.approx(list(wilson_interval(3, 4)))
    # the infeasible trial is no failure of a phase: only the feasible failure is counted there
    assert s["failures_by_phase"] == {"plan_place": 1}
    assert s["failures_by_reason"] == {"PLAN_FAILED:TIMEOUT": 1}
    (entry,) = s["infeasible_trials"]
    assert entry == {"scenario": "s", "trial": 4, "x_m": 0.733, "y_m": 1.0, "yaw_rad": 0.5, "phase": "compute_grasp",
                     "reason": "INFEASIBLE:NO_GRASP", "message": "8 IK solutions, none collision-free"}


def test_fallbacks_are_counted_per_name_and_their_wall_time_kept():
    s = pps.summarize_rows(_campaign())
    assert s["fallbacks"] == {"higher_lift": 1, "none": 2, "other_grasp_face": 2}   # feasible trials only
    assert s["fallbacks_of_successes"] == {"higher_lift": 1, "none": 1, "other_grasp_face": 2}
    assert s["wall_per_trial_s_with_fallback"]["max"] == pytest.approx(9.5)
    assert s["wall_per_trial_s_with_fallback"]["count"] == 2
    assert s["wall_per_trial_s"]["max"] == pytest.approx(9.5) and s["wall_per_trial_s"]["count"] == 5


def test_an_all_infeasible_group_has_no_rate():
    s = pps.summarize_rows([_row(0, success=False, infeasible=True, reason="INFEASIBLE:NO_GRASP")])
    assert s["feasible_trials"] == 0 and s["success_rate"] is None and s["wilson95"] == [None, None]
    assert s["infeasible"] == 1 and s["failures_by_phase"] == {}


def test_old_trials_csv_without_the_columns_summarizes_as_feasible_first_choice():
    rows = _campaign()[:4]
    for row in rows:
        del row["infeasible"], row["fallback"]
    s = pps.summarize_rows(rows)
    assert s["trials"] == s["feasible_trials"] == 4 and s["infeasible"] == 0 and s["infeasible_trials"] == []
    assert s["successes"] == 3 and s["fallbacks"] == {"none": 4}
    assert s["wall_per_trial_s_with_fallback"]["count"] == 0


def test_format_summary_prints_the_infeasible_trials_and_the_fallbacks():
    rows = _campaign()
    summary = {"per_scenario": {"s": pps.summarize_rows(rows)}, "overall": pps.summarize_rows(rows)}
    text = pps.format_summary(summary)
    header, line = text.splitlines()[:2]
    assert "infeas" in header and " 3/4 " in line and "75.0%" in line
    assert "fallbacks (trials using each): {'higher_lift': 1, 'other_grasp_face': 2}" in text
    assert "wall mean/max 8.75/9.50 s" in text
    assert f"s trial 4: x 0.733 y 1.000 yaw {math.degrees(0.5):.0f} deg: INFEASIBLE:NO_GRASP" in text


def test_format_summary_of_first_choice_feasible_trials_has_no_extra_lines():
    rows = [_row(0), _row(1)]
    summary = {"per_scenario": {"s": pps.summarize_rows(rows)}, "overall": pps.summarize_rows(rows)}
    assert len(pps.format_summary(summary).splitlines()) == 3


def test_the_report_table_shows_the_feasible_rate_and_lists_the_infeasible_trials(tmp_path):
    from rovi_system.report import render_pick_and_place
    rows = _campaign()
    summary = {"per_scenario": {"s": pps.summarize_rows(rows)}, "overall": pps.summarize_rows(rows)}
    text = "\n".join(render_pick_and_place(summary, tmp_path, tmp_path))
    assert "| s | 3/4 (75.0 %) |" in text and "| 4 | 0.733 | 1.000 | 0.50 | INFEASIBLE:NO_GRASP |" in text
    old = pps.summarize_rows([{k: v for k, v in r.items() if k not in ("infeasible", "fallback")} for r in rows[:4]])
    for key in ("feasible_trials", "infeasible", "infeasible_trials", "fallbacks"):   # a summary.json of before
        del old[key]
    text = "\n".join(render_pick_and_place({"per_scenario": {"s": old}, "overall": old}, tmp_path, tmp_path))
    assert "| s | 3/4 (75.0 %) |" in text and "Infeasible" not in text


def test_the_rate_target_is_the_random_layouts_for_a_random_layout_campaign():
    from types import SimpleNamespace
    targets = SimpleNamespace(success_rate_per_location=0.98, success_rate_random=0.97,
                              success_rate_random_layout=0.95, xy_error_mean_m=0.005, robot_obstacle_contacts=0,
                              wall_per_trial_s=10.0, rss_growth=0.1)
    experiment = SimpleNamespace(reference=SimpleNamespace(success=[], trials=[]), targets=targets)
    rows = [_row(i) for i in range(19)] + [_row(19, success=False, phase="plan_place", reason="PLAN_FAILED:x")]
    for random_poses, layout, target, met in ((False, False, 0.98, False), (True, False, 0.97, False),
                                              (True, True, 0.95, True), (False, True, 0.95, True)):
        summary = pps.summarize(rows, ["s"], experiment, random_poses, {"random_layout": layout})
        assert summary["targets"]["success_rate"]["target"] == target
        assert summary["targets"]["success_rate"]["met"] is met      # 19 of 20 feasible: 95 %
