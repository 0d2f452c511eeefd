"""rovi_system.record_cost without launching anything: the trial's wall time from the orchestrator's log lines and
the bad-argument exit code (nothing is timed here)."""
import math

from rovi_system.record_cost import TRIALS_DONE, main, trial_wall_s

LOG = """[INFO] [1797942560.343238, 0.992000]: trial 0 reset: start (0.00 s)
[INFO] [1797942560.649192, 2.028000]: trial 0 reset: success (0.30 s)
[ERROR] [1797942565.799593, 31.288000]: Got a transition callback on a goal handle that we're not tracking
[INFO] [1797942571.343238, 44.000000]: trial 0 home: success (0.80 s)
[INFO] [1797942572.0, 45.0]: pick_and_place: 1 of 1 trial(s) succeeded
"""


def test_trial_wall_is_first_to_last_phase_event():
    assert math.isclose(trial_wall_s(LOG), 11.0, abs_tol=1e-6)
    assert math.isnan(trial_wall_s("no events\n"))
    assert TRIALS_DONE.search(LOG) and not TRIALS_DONE.search(LOG.replace("succeeded", ""))


def test_bad_arguments_exit_2(capsys):
    assert main(["--pairs", "0"]) == 2
    assert main(["trials=3"]) == 2
    assert "name:=value" in capsys.readouterr().err
