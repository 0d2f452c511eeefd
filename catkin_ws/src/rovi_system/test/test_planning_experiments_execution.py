"""planning_sampling / planning_interpolation: sim execution of trajectories (tracking, efforts, contacts) and a
quick seeded planning_sampling run whose trajectories meet the limits and run without obstacle contact."""
import json

import numpy as np
import pytest
from ros_utils.transforms import make_transform

from rovi_system.experiments import planning_sampling as ps

HOME = np.array([1.57, -1.57, 1.57, 1.57, 1.57, 0.0])


@pytest.fixture(scope="module")
def executor():
    ex = ps.SimExecutor(["coffecan1", "mug1", "crate1"], "bottle", make_transform((0.40, 1.05, 0.75)))
    yield ex
    ex.close()


def _trajectory(goal, duration_s=1.5, dt=0.001):
    import ur5_planner as up
    return up.linear_trajectory(np.array([HOME, goal]), np.pi, 1.0, dt)


def test_free_motion_tracks_without_contacts(executor):
    traj = _trajectory(HOME + np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.5]))
    m = executor.execute(traj)
    assert m.ok, m.message
    assert m.max_tracking_error_rad < 0.01
    assert 0.0 < m.max_effort_ratio < 1.0 and m.saturated_cycles == 0
    assert m.contacts(["table", "coffecan1", "mug1", "crate1", "object"]) == 0
    assert m.executed_s >= traj.duration_s - 1e-9


def test_motion_into_the_table_is_seen_as_contacts(executor):
    # shoulder lift down: the forearm and wrist sweep down onto the bottle and the table in front of the base
    m = executor.execute(_trajectory(HOME + np.array([0.0, 1.4, 0.0, 0.0, 0.0, 0.0])))
    assert m.contacts(["table", "crate1", "coffecan1", "mug1", "object"]) > 0
    assert max(m.max_penetration_m.values()) > 0.0
    assert not m.ok and m.max_tracking_error_rad > 0.1     # blocked: the path tolerance aborts the goal


def test_the_object_stays_where_it_was_moved(executor):
    world_T_obj = make_transform((0.65, 1.05, 0.75))
    executor.move_object(world_T_obj)
    executor.execute(_trajectory(HOME + np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.0])))
    np.testing.assert_allclose(executor.object_pose()[:3, 3], world_T_obj[:3, 3], atol=1e-6)
    executor.move_object(make_transform((0.40, 1.05, 0.75)))


def test_quick_planning_sampling_run(tmp_path):
    """--quick: RRTConnect, one query per location, each executed at both acceleration limits."""
    out = tmp_path / "run"
    code = ps.main(["--out", str(out), "--quick", "--no-plots", "--quiet"])
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    check = summary["targets"]["RRTConnect"]
    assert check["success_100_percent"] and check["limits_respected"] and check["trajectories_collision_free"]
    assert check["executed"] == 6 and check["executed_obstacle_contacts"] == 0
    stats = summary["groups"]["RRTConnect"]["all"]
    assert stats["max_velocity_ratio_a0"] <= 1.0 + 1e-9 and stats["max_acceleration_ratio_a1"] <= 1.0 + 1e-9
    for i in range(2):
        assert stats[f"duration_s_a{i}"]["min"] >= stats[f"lower_bound_s_a{i}"]["min"] - 1e-9
        assert stats[f"execution_a{i}"]["controller_succeeded"] == 3
    rows = ps.read_trials(out / "trials.csv")
    assert len(rows) == 3 and all(r["executed_a1"] for r in rows)
    assert summary["experiment"] == "planning_sampling" and summary["seed"] == 0
    # --summarize-only recomputes the summary from the rows without planning again
    (out / "summary.json").unlink()
    assert ps.main(["--out", str(out), "--quick", "--summarize-only", "--no-plots", "--quiet"]) == 0
    again = json.loads((out / "summary.json").read_text())
    assert again["groups"] == summary["groups"] and "note_partial" in again
    assert len(ps.read_trials(out / "trials.csv")) == 3
