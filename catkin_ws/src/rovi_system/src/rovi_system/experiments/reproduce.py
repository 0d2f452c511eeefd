"""reproduce: every experiment at the report's protocol into DIR/<experiment>/, then the report (DIR/report.md).

    rosrun rovi_system reproduce --out DIR [--quick] [--seed S] [--only NAME ...] [--resume]

Each experiment runs as a subprocess of its own rosrun script (the same Python), with --out DIR/<name> and --seed
S, so a crash or a native abort in one does not take the others down. --quick is a reduced protocol of a few
minutes in all (2 trials per location, 3 random poses, 1 planner, a coarse grid): it passes --quick to every
script that has it, else the reduced flags listed here. Logs go to DIR/logs/<name>.log and the outcome of every
step to DIR/reproduce.json. An experiment's exit code 1 means "ran, some target missed" (its summary says which);
any other non-zero code is a failed step. --resume skips the steps whose summary.json exists and passes --resume
to the others that support it.
Exit code 0 when every step produced its summary.json, 1 when one did not, 2 for bad input. Ctrl-C (or SIGTERM)
stops the step in flight as a Ctrl-C stops that experiment (each step runs in a session of its own and gets one
SIGINT per Ctrl-C: the first stops it cleanly, a second at once), then reproduce stops: exit 130, --resume continues.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from rovi_system.experiments.stop_signals import wait_forwarding_interrupts


def package_dir() -> Path:
    """rovi_system's folder (scripts/, scenarios/); not pipeline.config's, whose import pulls in the whole pipeline."""
    return Path(__file__).resolve().parents[3]


@dataclasses.dataclass(frozen=True)
class Step:
    """One experiment run: DIR/<name>, by ``script`` with ``args`` (+ ``full_args`` at the report's protocol, or
    --quick / ``quick_args`` when the script has no --quick)."""
    name: str
    script: str
    args: Tuple[str, ...] = ()
    full_args: Tuple[str, ...] = ()
    quick_args: Tuple[str, ...] = ()


STEPS: Tuple[Step, ...] = (
    Step("planning_interpolation", "planning_interpolation", quick_args=("--repetitions", "2", "--no-execute")),
    Step("planning_sampling", "planning_sampling",
         quick_args=("--iterations", "2", "--planners", "PRM", "--execute", "1")),
    Step("pose_estimation_ransac", "pose_estimation", ("--method", "ransac"),
         quick_args=("--poses", "2", "--iterations", "1", "--empty-scenes", "1")),
    Step("pose_estimation_linemod", "pose_estimation", ("--method", "linemod"),
         quick_args=("--poses", "2", "--iterations", "1", "--empty-scenes", "1")),
    Step("pick_and_place", "pick_and_place", full_args=("--trials", "30"), quick_args=("--trials", "2")),
    Step("pick_and_place_random", "pick_and_place",
         ("--random-poses", "--scenario", "scenarios/pick_location_1.yaml"), full_args=("--trials", "100"),
         quick_args=("--trials", "3")),
    Step("reachability", "reachability", quick_args=("--quick",)),
)
STEP_NAMES = tuple(step.name for step in STEPS)


def script_path(script: str) -> Path:
    return package_dir() / "scripts" / script


def script_flags(script: str) -> str:
    """The --help text of a script (its option list), to learn whether it has --quick / --resume."""
    done = subprocess.run([sys.executable, str(script_path(script)), "--help"], capture_output=True, text=True,
                          timeout=300)
    return done.stdout


def command(step: Step, out_dir: Path, seed: int, quick: bool, resume: bool, flags: str) -> List[str]:
    """The command line of ``step`` (``flags``: the script's --help text)."""
    has = {flag: flag in flags.split() or f"[{flag}]" in flags for flag in ("--quick", "--resume")}
    cmd = [sys.executable, str(script_path(step.script)), *step.args, "--out", str(out_dir / step.name),
           "--seed", str(seed)]
    if quick:
        cmd += ["--quick"] if has["--quick"] else list(step.quick_args)
    else:
        cmd += list(step.full_args)
    if resume and has["--resume"]:
        cmd.append("--resume")
    return cmd


def run_step(step: Step, out_dir: Path, cmd: List[str]) -> dict:
    """Run one step, its output into DIR/logs/<name>.log; the outcome as a dict."""
    log_path = out_dir / "logs" / f"{step.name}.log"
    log_path.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with log_path.open("w") as log:
        rc = _run_child(cmd, log)
    has_summary = (out_dir / step.name / "summary.json").exists()
    status = ("ok" if rc == 0 else "targets missed") if rc in (0, 1) and has_summary else "failed"
    return {"name": step.name, "command": cmd, "exit_code": rc, "status": status,
            "wall_s": time.perf_counter() - t0, "summary": has_summary, "log": str(log_path)}


class StepInterrupted(KeyboardInterrupt):
    """reproduce was stopped while a step ran; the step has exited with ``exit_code``."""

    def __init__(self, exit_code: int):
        super().__init__(f"the step exited with code {exit_code}")
        self.exit_code = exit_code


def _run_child(cmd: List[str], log) -> int:
    """The step's exit code. The step runs in a session of its own, so a terminal's Ctrl-C reaches reproduce only,
    which forwards one SIGINT per Ctrl-C (subprocess.run would SIGKILL it 0.25 s after the first: a ROS graph
    half stopped); once the step has exited, StepInterrupted."""
    process = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=str(package_dir()),
                               start_new_session=True)
    rc, interrupted = wait_forwarding_interrupts(process)
    if interrupted:
        raise StepInterrupted(rc)
    return rc


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="reproduce", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True, help="results folder: DIR/<experiment>/, DIR/report.md")
    parser.add_argument("--seed", type=int, default=0, help="seed of every experiment (default 0)")
    parser.add_argument("--quick", action="store_true", help="a reduced protocol of a few minutes in all")
    parser.add_argument("--only", nargs="+", choices=STEP_NAMES, default=None, metavar="NAME",
                        help=f"run only these steps (of {', '.join(STEP_NAMES)})")
    parser.add_argument("--resume", action="store_true",
                        help="skip the steps with a summary.json, resume the others where they support it")
    return parser


def reproduce(out_dir: Path, seed: int = 0, quick: bool = False, only: Optional[Sequence[str]] = None,
              resume: bool = False, runner: Callable[[Step, Path, List[str]], dict] = run_step,
              stream=sys.stdout) -> List[dict]:
    """Run the steps in order (all, or ``only``), write DIR/reproduce.json and return the outcomes."""
    steps = [s for s in STEPS if only is None or s.name in only]
    out_dir.mkdir(parents=True, exist_ok=True)
    flags: Dict[str, str] = {}
    outcomes = []
    for i, step in enumerate(steps, 1):
        if resume and (out_dir / step.name / "summary.json").exists():
            outcomes.append({"name": step.name, "status": "ok", "skipped": "summary.json exists (--resume)"})
            print(f"[{i}/{len(steps)}] {step.name}: done before, skipped", file=stream, flush=True)
            continue
        if step.script not in flags:
            flags[step.script] = script_flags(step.script)
        cmd = command(step, out_dir, seed, quick, resume, flags[step.script])
        print(f"[{i}/{len(steps)}] {step.name}: {' '.join(cmd[1:])}", file=stream, flush=True)
        outcome = runner(step, out_dir, cmd)
        print(f"    {outcome['status']} (exit {outcome['exit_code']}, {outcome['wall_s']:.0f} s; log "
              f"{outcome['log']})", file=stream, flush=True)
        outcomes.append(outcome)
    record = {"seed": seed, "quick": quick, "steps": outcomes}
    (out_dir / "reproduce.json").write_text(json.dumps(record, indent=2))
    return outcomes


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if args.out.exists() and not args.out.is_dir():
        print(f"reproduce: error: --out {args.out} is not a folder", file=sys.stderr)
        return 2
    previous = signal.signal(signal.SIGTERM, signal.default_int_handler)     # SIGTERM stops it as Ctrl-C does
    try:
        outcomes = reproduce(args.out, args.seed, args.quick, args.only, args.resume)
    except KeyboardInterrupt as stop:
        code = f" (the step in flight exited with code {stop.exit_code})" if isinstance(stop, StepInterrupted) else ""
        print(f"\nreproduce: stopped{code}; --resume continues in {args.out}", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    from rovi_system import report
    report_rc = report.main([str(args.out)]) if any(o.get("summary", o.get("skipped")) for o in outcomes) else 1
    failed = [o["name"] for o in outcomes if o["status"] == "failed"]
    if failed:
        print(f"reproduce: failed steps: {', '.join(failed)} (see DIR/logs/)", file=sys.stderr)
    return 0 if not failed and report_rc == 0 else 1
