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


def test_trial_log_header_only_file_is_not_a_campaign(tmp_path):
    path = tmp_path / "trials.csv"
    TrialLog(path, ["trial", "success"])                  # a run that stopped before its first row
    log = TrialLog(path, ["trial", "success"])            # ...does not block a new one
    log.append_rows([{"trial": 0, "success": 1}, {"trial": 1, "success": 0}])
    assert [r["trial"] for r in log.rows()] == ["0", "1"]


def test_trial_log_resume_keeps_multiline_cells_and_drops_only_a_torn_last_row(tmp_path):
    from rovi_system.trial_log import MalformedRowError
    path = tmp_path / "trials.csv"
    log = TrialLog(path, ["trial", "message"])
    log.append({"trial": 0, "message": "two\nlines"})     # quoted by csv: one row over two lines
    log.append({"trial": 1, "message": "ok"})
    complete = path.read_bytes()
    resumed = TrialLog(path, ["trial", "message"], resume=True, key_types={"trial": int})
    assert resumed.dropped is None and path.read_bytes() == complete
    path.write_bytes(complete + b"2,cut")
    resumed = TrialLog(path, ["trial", "message"], resume=True, key_types={"trial": int})
    assert resumed.dropped == (5, "no line break at its end (a torn write)") and path.read_bytes() == complete
    path.write_bytes(complete.replace(b"1,ok", b"x,ok") + b"2,ok\r\n")
    with pytest.raises(MalformedRowError, match=r"trials.csv:4: malformed row \(its trial 'x' is not an int\)"):
        TrialLog(path, ["trial", "message"], resume=True, key_types={"trial": int})
