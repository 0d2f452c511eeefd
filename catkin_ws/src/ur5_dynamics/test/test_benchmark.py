"""ur5_dynamics.benchmark (the logic behind `rosrun ur5_dynamics benchmark`) on a tiny run: files, fields, seeding."""
import csv
import json

import pytest

from ur5_dynamics import benchmark


def test_tiny_run_writes_summary_csv_and_is_seeded(tmp_path):
    timings = benchmark.run(seed=3, poses=20, number=2, repeats=1)
    result = benchmark.write_results(tmp_path, timings)
    assert json.loads((tmp_path / "summary.json").read_text()) == result
    assert result["seed"] == 3 and result["poses"] == 20
    assert set(benchmark.CONTRACT_CALLS) <= set(result["per_call_us"])
    assert set(result["targets_met"]) == {"one_python_call_le_10us", "mass_coriolis_gravity_le_20us",
                                          "inv_kin_batch_le_5us_per_pose", "inv_kin_core_le_2us_per_pose"}
    with open(tmp_path / "timings.csv", newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert [row["call"] for row in rows][-2:] == ["inv_kin_batch_per_pose", "inv_kin_core_per_pose"]
    if result["ur_analytic_ik"]["available"]:
        assert result["ur_analytic_ik"]["solution_sets_agree_fraction"] == 1.0
    # the poses (and so the solution count) depend only on the seed
    assert benchmark.run(seed=3, poses=20, number=1, repeats=1).mean_solutions == timings.mean_solutions


def test_bad_sizes_raise():
    with pytest.raises(ValueError, match="poses >= 2"):
        benchmark.run(poses=1)
