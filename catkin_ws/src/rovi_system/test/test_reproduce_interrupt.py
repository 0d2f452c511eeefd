"""reproduce stops on Ctrl-C as its step does: the step (in a session of its own) gets the SIGINT forwarded, stops
cleanly (exit 130, its trial in flight not recorded), and then reproduce stops; nothing is left running."""
import csv
import os
import signal
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))   # pytest's importlib mode does not add test/
import campaign_fakes as fakes  # noqa: E402  pylint: disable=wrong-import-position

# The wrapper takes Ctrl-C as a terminal's foreground job does: a suite started in the background (``cmd &`` in a
# script) passes SIGINT down as ignored, and Python then installs no KeyboardInterrupt handler of its own.
WRAPPER = """
import signal
import sys
from pathlib import Path
from rovi_system.experiments import reproduce
signal.signal(signal.SIGINT, signal.default_int_handler)
try:
    reproduce.run_step(reproduce.Step("fake", "fake"), Path(sys.argv[1]), sys.argv[2:])
except reproduce.StepInterrupted as stop:
    print(f"step exit {stop.exit_code}", file=sys.stderr)
    sys.exit(130)
"""


def _rows(path):
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def test_ctrl_c_reaches_the_step_once_and_then_stops_reproduce(tmp_path):
    out = tmp_path / "reproduce"
    step_log = out / "logs" / "fake.log"
    command = [sys.executable, "-c", WRAPPER, str(out),
               *fakes.fake_command("--out", out / "fake", "--trials-n", 3, "--hang-from", 1)]
    child = fakes.Child(command, tmp_path / "wrapper.err")
    tree = set()
    try:
        child.wait_for(lambda: step_log.exists() and "[trial 1] start" in step_log.read_text(), what="trial 1")
        tree = fakes.descendants(child.process.pid)
        assert tree                                          # the step, in a session of its own
        child.signal(signal.SIGINT)                          # what a terminal's Ctrl-C sends: reproduce only
        assert child.wait(timeout_s=120.0) == 130, child.stderr()
        assert "step exit 130" in child.stderr()
        assert "stopped by SIGINT" in step_log.read_text() and "exiting now" not in step_log.read_text()
        assert [r["trial"] for r in _rows(out / "fake" / "trials.csv")] == ["0"]
        assert not fakes.alive(tree)
    finally:
        child.stop()
        for pid in fakes.alive(tree):
            os.kill(pid, signal.SIGKILL)



PARALLEL_WRAPPER = """
import signal
import sys
from pathlib import Path
from rovi_system.experiments import reproduce
signal.signal(signal.SIGINT, signal.default_int_handler)
out, commands = Path(sys.argv[1]), [c.split("\\x1f") for c in sys.argv[2:]]
work = [lambda i=i, c=c: reproduce.run_step(reproduce.Step(f"fake{i}", "fake"), out, c) for i, c in enumerate(commands)]
try:
    reproduce._run_parallel(2, work)
except reproduce.StepInterrupted:
    sys.exit(130)
"""


def test_ctrl_c_with_jobs_reaches_every_running_step(tmp_path):
    out = tmp_path / "reproduce"
    commands = [fakes.fake_command("--out", out / f"fake{i}", "--trials-n", 3, "--hang-from", 1) for i in range(2)]
    logs = [out / "logs" / f"fake{i}.log" for i in range(2)]
    child = fakes.Child([sys.executable, "-c", PARALLEL_WRAPPER, str(out),
                         *["\x1f".join(map(str, c)) for c in commands]], tmp_path / "wrapper.err")
    tree = set()
    try:
        child.wait_for(lambda: all(p.exists() and "[trial 1] start" in p.read_text() for p in logs),
                       what="trial 1 of both steps")
        tree = fakes.descendants(child.process.pid)
        child.signal(signal.SIGINT)
        assert child.wait(timeout_s=120.0) == 130, child.stderr()
        for i, log in enumerate(logs):
            assert "stopped by SIGINT" in log.read_text(), log.read_text()
            assert [r["trial"] for r in _rows(out / f"fake{i}" / "trials.csv")] == ["0"]
        assert not fakes.alive(tree)
    finally:
        child.stop()
        for pid in fakes.alive(tree):
            os.kill(pid, signal.SIGKILL)
