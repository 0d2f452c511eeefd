"""A trial's row depends only on (campaign seed, scenario, trial index), not on the trials run before it in the same
process (issue 17, item 2): each reset starts from the physics state saved at load (SimWorkcell), the planning scene
is rebuilt and OMPL is seeded per plan (MotionGenerator.start_trial, MotionPlanner.seed_plans). Trials 0..2 of a
campaign run in one process equal each of them re-run alone (``--trial K``, a fresh process), apart from the
timing, RSS, descriptor and thread columns. No Ray here: this is the serial path every worker uses."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ray_support as support  # noqa: E402  pylint: disable=wrong-import-position


@pytest.fixture(autouse=True)
def _serial(monkeypatch):
    monkeypatch.delenv("RAY_ADDRESS", raising=False)       # RAY_ADDRESS alone would make a campaign parallel


def test_trials_run_in_one_process_equal_each_trial_run_alone(tmp_path):
    out = tmp_path / "campaign"
    done = support.run(out, "--trials", 3, stderr_path=tmp_path / "campaign.err")
    assert done.returncode == 0, done.stderr
    campaign = support.by_trial(support.rows(out / "trials.csv"))
    assert sorted(k for _, k in campaign) == ["0", "1", "2"]
    for k in (1, 2):                # trial 0 runs first in both: the later trials are the ones with a history
        alone = support.run(out, "--trials", 3, "--trial", k, stderr_path=tmp_path / f"trial_{k}.err")
        assert alone.returncode == 0, alone.stderr
        (row,) = support.rows(out / f"trial_{k}.csv")
        key = ("pick_location_1", str(k))
        assert support.outcome(row) == support.outcome(campaign[key]), f"trial {k} differs from the campaign's"
