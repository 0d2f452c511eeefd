"""rovi_system.stats and rovi_system.trial_log."""
import pytest

from rovi_system.stats import describe, wilson_interval
from rovi_system.trial_log import TrialLog


def test_wilson_interval_known_values():
    low, high = wilson_interval(25, 30)           # 83.3 %, the original's location 0
    assert low == pytest.approx(0.6644, abs=1e-3) and high == pytest.approx(0.9266, abs=1e-3)
    low, high = wilson_interval(30, 30)
    assert high == pytest.approx(1.0) and low == pytest.approx(0.8865, abs=1e-3)
    with pytest.raises(ValueError):
        wilson_interval(3, 0)
    with pytest.raises(ValueError):
        wilson_interval(5, 4)


def test_describe_ignores_missing_values():
    stats = describe([1.0, None, 3.0, float("nan")])
    assert stats["count"] == 2 and stats["mean"] == 2.0 and stats["median"] == 2.0
    assert describe([])["mean"] is None


def test_trial_log_persists_and_resumes(tmp_path):
    path = tmp_path / "trials.csv"
    log = TrialLog(path, ["trial", "success"])
    log.append({"trial": 0, "success": 1})
    log.append({"trial": 1, "success": 0})
    with pytest.raises(FileExistsError):
        TrialLog(path, ["trial", "success"])
    resumed = TrialLog(path, ["trial", "success"], resume=True)
    assert resumed.completed_trials() == {0, 1}
    with pytest.raises(ValueError, match="columns"):
        TrialLog(path, ["trial", "other"], resume=True)
    with pytest.raises(ValueError, match="unknown columns"):
        resumed.append({"trial": 2, "bogus": 1})
