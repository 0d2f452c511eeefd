"""reproduce: every experiment at the report's protocol into DIR/<experiment>/, then the report (DIR/report.md).

    rosrun rovi_system reproduce --out DIR [--quick] [--seed S] [--only NAME ... | --group NAME] [--jobs N] [--resume]

Each experiment runs as a subprocess of its own rosrun script (the same Python), with --out DIR/<name> and --seed
S, so a crash or a native abort in one does not take the others down. --quick is a reduced protocol of a few
minutes in all (2 trials per location, 3 random poses, 1 planner, a coarse grid): it passes --quick to every
script that has it, else the reduced flags listed here. Logs go to DIR/logs/<name>.log and the outcome of every
step to DIR/reproduce.json. An experiment's exit code 1 means "ran, some target missed" (its summary says which);
any other non-zero code is a failed step. --resume skips the steps whose summary.json exists and passes --resume
to the others that support it. --jobs N runs N steps at once (each is one process: at most the cores, and the
steps' wall times then include the other's load). --group NAME runs a named set (issue13: the figures of that
issue's closing note).
Exit code 0 when every step produced its summary.json, 1 when one did not, 2 for bad input. Ctrl-C (or SIGTERM)
stops the steps in flight as a Ctrl-C stops that experiment (each step runs in a session of its own and gets one
SIGINT per Ctrl-C: the first stops it cleanly, a second at once), then reproduce stops: exit 130, --resume continues.
"""
from __future__ import annotations

import argparse
import concurrent.futures
import dataclasses
import json
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Set, Tuple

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
    # issue 13: the whole pick pad, random layouts, depth noise and LineMod in the loop
    Step("pick_and_place_random_bottle", "pick_and_place",
         ("--random-poses", "--scenario", "scenarios/bottle_location_1.yaml"), full_args=("--trials", "100"),
         quick_args=("--trials", "3")),
    Step("pick_and_place_random_layout", "pick_and_place",
         ("--random-layout", "--random-poses", "--scenario", "scenarios/pick_location_1.yaml"),
         full_args=("--trials", "100"), quick_args=("--trials", "3")),
    *(Step(f"pick_and_place_noise_{mm}mm", "pick_and_place", ("--kinect-depth-sigma", f"{mm / 1000:.3f}"),
           full_args=("--trials", "30"), quick_args=("--trials", "1")) for mm in (4, 8, 12)),
    Step("pick_and_place_linemod", "pick_and_place", ("--estimator", "linemod"), full_args=("--trials", "30"),
         quick_args=("--trials", "1")),
    Step("pick_area", "pick_area", quick_args=("--quick",)),
    # issue 13's run-time check: the estimator against the old whole-model ICP on one reduced protocol, run last
    # (with --jobs 2 mostly side by side, under one load)
    *(Step(name, "pose_estimation", ("--method", "ransac", "--sigmas", "0", "4", "8", "12", "--empty-scenes", "0",
                                     *extra),
           full_args=("--poses", "10", "--iterations", "5"), quick_args=("--poses", "2", "--iterations", "1"))
      for name, extra in (("pose_estimation_ransac_cpu", ()),
                          ("pose_estimation_ransac_old_icp",
                           ("--params", "{icp: {method: point_to_plane, visible_only: false, max_iterations: 10}}")))),
)
STEP_NAMES = tuple(step.name for step in STEPS)
# Named sets of steps (--group): the figures of one issue's closing note, regenerated by one command.
GROUPS: Dict[str, Tuple[str, ...]] = {
    "issue13": ("pose_estimation_ransac", "pick_and_place", "pick_and_place_random", "pick_and_place_random_bottle",
                "pick_and_place_random_layout", "pick_and_place_noise_4mm", "pick_and_place_noise_8mm",
                "pick_and_place_noise_12mm", "pick_and_place_linemod", "pick_area", "pose_estimation_ransac_cpu",
                "pose_estimation_ransac_old_icp"),
}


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


# The steps' processes while they run (--jobs > 1: the main thread forwards a Ctrl-C to each of them).
_RUNNING: Set[subprocess.Popen] = set()
_RUNNING_LOCK = threading.Lock()


def _run_child(cmd: List[str], log) -> int:
    """The step's exit code. The step runs in a session of its own, so a terminal's Ctrl-C reaches reproduce only,
    which forwards one SIGINT per Ctrl-C (subprocess.run would SIGKILL it 0.25 s after the first: a ROS graph
    half stopped); once the step has exited, StepInterrupted."""
    process = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=str(package_dir()),
                               start_new_session=True)
    with _RUNNING_LOCK:
        _RUNNING.add(process)
    try:
        rc, interrupted = wait_forwarding_interrupts(process)
    finally:
        with _RUNNING_LOCK:
            _RUNNING.discard(process)
    if interrupted:
        raise StepInterrupted(rc)
    return rc


def _interrupt_running_steps() -> None:
    with _RUNNING_LOCK:
        for process in _RUNNING:
            if process.poll() is None:
                process.send_signal(signal.SIGINT)


def _run_parallel(jobs: int, work: List[Callable[[], dict]]) -> List[dict]:
    """``work`` on ``jobs`` threads, the outcomes in ``work``'s order. A Ctrl-C in the main thread is forwarded to
    every running step (one SIGINT each); the steps not started yet are dropped; once the running ones have
    exited, StepInterrupted."""
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(w) for w in work]
        interrupted = False
        while True:
            try:
                concurrent.futures.wait(futures)
                break
            except KeyboardInterrupt:
                interrupted = True
                for future in futures:
                    future.cancel()
                _interrupt_running_steps()
        if interrupted:
            raise StepInterrupted(130)
        return [f.result() for f in futures]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="reproduce", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True, help="results folder: DIR/<experiment>/, DIR/report.md")
    parser.add_argument("--seed", type=int, default=0, help="seed of every experiment (default 0)")
    parser.add_argument("--quick", action="store_true", help="a reduced protocol of a few minutes in all")
    parser.add_argument("--only", nargs="+", choices=STEP_NAMES, default=None, metavar="NAME",
                        help=f"run only these steps (of {', '.join(STEP_NAMES)})")
    parser.add_argument("--group", choices=sorted(GROUPS), default=None,
                        help="run a named set of steps (issue13: " + ", ".join(GROUPS["issue13"]) + ")")
    parser.add_argument("--jobs", type=int, default=1,
                        help="steps run at once (default 1; each step is one process, so at most the cores)")
    parser.add_argument("--resume", action="store_true",
                        help="skip the steps with a summary.json, resume the others where they support it")
    return parser


def reproduce(out_dir: Path, seed: int = 0, quick: bool = False, only: Optional[Sequence[str]] = None,
              resume: bool = False, runner: Callable[[Step, Path, List[str]], dict] = run_step,
              stream=sys.stdout, jobs: int = 1) -> List[dict]:
    """Run the steps (all, or ``only``) in order, ``jobs`` at a time, write DIR/reproduce.json and return the
    outcomes (in the steps' order)."""
    steps = [s for s in STEPS if only is None or s.name in only]
    out_dir = Path(out_dir).resolve()      # the steps run in the package's folder: a relative DIR would land there
    out_dir.mkdir(parents=True, exist_ok=True)
    flags: Dict[str, str] = {}
    work: List[Callable[[], dict]] = []
    for i, step in enumerate(steps, 1):
        if resume and (out_dir / step.name / "summary.json").exists():
            skipped = {"name": step.name, "status": "ok", "skipped": "summary.json exists (--resume)"}
            work.append(lambda skipped=skipped: skipped)
            print(f"[{i}/{len(steps)}] {step.name}: done before, skipped", file=stream, flush=True)
            continue
        if step.script not in flags:
            flags[step.script] = script_flags(step.script)
        cmd = command(step, out_dir, seed, quick, resume, flags[step.script])

        def run(i=i, step=step, cmd=cmd) -> dict:
            print(f"[{i}/{len(steps)}] {step.name}: {' '.join(cmd[1:])}", file=stream, flush=True)
            outcome = runner(step, out_dir, cmd)
            print(f"    [{i}/{len(steps)}] {step.name}: {outcome['status']} (exit {outcome['exit_code']}, "
                  f"{outcome['wall_s']:.0f} s; log {outcome['log']})", file=stream, flush=True)
            return outcome
        work.append(run)
    outcomes = [w() for w in work] if jobs <= 1 else _run_parallel(jobs, work)
    record = {"seed": seed, "quick": quick, "jobs": jobs, "steps": outcomes}
    (out_dir / "reproduce.json").write_text(json.dumps(record, indent=2))
    return outcomes


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.group and args.only:
        parser.error("--group and --only exclude each other")
    only = GROUPS[args.group] if args.group else args.only
    if not 1 <= args.jobs <= 64:
        parser.error(f"--jobs must be in [1, 64], got {args.jobs}")
    if args.out.exists() and not args.out.is_dir():
        print(f"reproduce: error: --out {args.out} is not a folder", file=sys.stderr)
        return 2
    previous = signal.signal(signal.SIGTERM, signal.default_int_handler)     # SIGTERM stops it as Ctrl-C does
    try:
        outcomes = reproduce(args.out, args.seed, args.quick, only, args.resume, jobs=args.jobs)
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
