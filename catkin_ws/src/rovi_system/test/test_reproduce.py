"""rosrun rovi_system reproduce: the command of every step, the record, and a real --quick run of the fast steps.

The real run (test_quick_reproduce_of_the_fast_experiments) checks that every step's summary.json exists and that
the report names every step's table; it runs the steps fast enough for the suite (reachability ~15 s, planning_sampling
and pose_estimation ransac ~25 s each at --quick on 2 busy cores). pick_and_place --quick (6 trials) is covered without
physics by test_pick_and_place_experiment.py; linemod's --quick takes minutes (its templates)."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from ros_utils.testing import stop_process_tree
from rovi_system.experiments import reproduce as rp

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"
FAST_STEPS = ["planning_sampling", "pose_estimation_ransac", "reachability"]


def _step(name):
    return next(s for s in rp.STEPS if s.name == name)


def test_every_experiment_of_the_report_is_a_step():
    assert set(rp.STEP_NAMES) == {"planning_interpolation", "planning_sampling", "pose_estimation_ransac",
                                  "pose_estimation_linemod", "pick_and_place", "pick_and_place_random",
                                  "reachability", "pick_and_place_random_bottle", "pick_and_place_random_layout",
                                  "pick_and_place_noise_4mm", "pick_and_place_noise_8mm", "pick_and_place_noise_12mm",
                                  "pick_and_place_linemod", "pick_area", "pose_estimation_ransac_ab"}
    for step in rp.STEPS:
        assert rp.script_path(step.script).exists(), step.script
    for group, names in rp.GROUPS.items():
        assert set(names) <= set(rp.STEP_NAMES), group


def test_the_run_time_check_runs_the_old_icp_as_the_baseline():
    """issue 13's run-time check: the old whole-model ICP's parameters, on the same observations."""
    from rovi_system.experiments import pose_estimation as pe
    step = _step("pose_estimation_ransac_ab")
    value = step.args[step.args.index("--baseline-params") + 1]
    assert pe._params_mapping(value) == {"icp": {"method": "point_to_plane", "visible_only": False,
                                                 "max_iterations": 10}}


def test_every_scenario_a_step_names_exists():
    for step in rp.STEPS:
        for flag, value in zip(step.args, step.args[1:]):
            if flag == "--scenario":
                assert (rp.package_dir() / value).is_file(), (step.name, value)


def test_jobs_run_steps_at_once_and_keep_their_order(tmp_path, monkeypatch):
    import threading
    both_running = threading.Barrier(2, timeout=60)      # each of the first two waits for the other: parallel

    def fake_runner(step, out_dir, cmd):
        if step.name in ("planning_sampling", "reachability"):
            both_running.wait()
        return {"name": step.name, "command": cmd, "exit_code": 0, "status": "ok", "wall_s": 0.0, "summary": False,
                "log": "-"}

    monkeypatch.setattr(rp, "script_flags", lambda script: "[--quick]")
    outcomes = rp.reproduce(tmp_path, quick=True, only=["reachability", "planning_sampling"], runner=fake_runner,
                            jobs=2)
    assert [o["name"] for o in outcomes] == ["planning_sampling", "reachability"]
    assert json.loads((tmp_path / "reproduce.json").read_text())["jobs"] == 2


def test_a_relative_out_is_taken_from_the_callers_folder(tmp_path, monkeypatch):
    ran = []
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(rp, "script_flags", lambda script: "[--quick]")
    rp.reproduce(Path("rel"), quick=True, only=["reachability"],
                 runner=lambda step, out_dir, cmd: ran.append(cmd) or {"name": step.name, "status": "ok",
                                                                       "exit_code": 0, "wall_s": 0.0, "log": "-"})
    out = cmd_out = ran[0][ran[0].index("--out") + 1]
    assert Path(out).is_absolute() and Path(cmd_out) == tmp_path / "rel" / "reachability"
    assert (tmp_path / "rel" / "reproduce.json").exists()


def test_group_and_only_exclude_each_other(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        rp.main(["--out", str(tmp_path), "--group", "issue13", "--only", "reachability"])
    assert stop.value.code == 2 and "exclude each other" in capsys.readouterr().err


def test_commands_use_quick_where_the_script_has_it_else_the_reduced_flags(tmp_path):
    random = _step("pick_and_place_random")
    full = rp.command(random, tmp_path, 4, quick=False, resume=False, flags="usage: [--quick] [--resume]")
    assert full[2:] == ["--random-poses", "--scenario", "scenarios/pick_location_1.yaml", "--out",
                        str(tmp_path / "pick_and_place_random"), "--seed", "4", "--trials", "100"]
    quick = rp.command(random, tmp_path, 4, quick=True, resume=True, flags="usage: [--quick] [--resume]")
    assert quick[-2:] == ["--quick", "--resume"] and "100" not in quick
    old_style = rp.command(_step("planning_sampling"), tmp_path, 0, quick=True, resume=True,
                           flags="usage: planning_sampling [--iterations N]")
    assert old_style[-6:] == ["--iterations", "2", "--planners", "PRM", "--execute", "1"]


def test_record_and_resume_with_a_fake_runner(tmp_path, monkeypatch):
    ran = []

    def fake_runner(step, out_dir, cmd):
        ran.append(step.name)
        (out_dir / step.name).mkdir(parents=True, exist_ok=True)
        (out_dir / step.name / "summary.json").write_text(json.dumps({"experiment": step.script}))
        return {"name": step.name, "command": cmd, "exit_code": 1, "status": "targets missed", "wall_s": 0.0,
                "summary": True, "log": "-"}

    monkeypatch.setattr(rp, "script_flags", lambda script: "[--quick]")     # no subprocess for --help
    outcomes = rp.reproduce(tmp_path, quick=True, only=["reachability", "pick_and_place"], runner=fake_runner)
    assert ran == ["pick_and_place", "reachability"] and [o["status"] for o in outcomes] == ["targets missed"] * 2
    record = json.loads((tmp_path / "reproduce.json").read_text())
    assert record["quick"] and [s["name"] for s in record["steps"]] == ran
    rp.reproduce(tmp_path, quick=True, only=["reachability"], resume=True, runner=fake_runner)
    assert ran == ["pick_and_place", "reachability"]                           # done before: skipped


def test_bad_arguments_exit_2(tmp_path):
    with pytest.raises(SystemExit) as exit_info:
        rp.main(["--out", str(tmp_path), "--only", "no_such_experiment"])
    assert exit_info.value.code == 2


def test_quick_reproduce_of_the_fast_experiments(tmp_path):
    """Checks: every step's summary.json exists, reproduce.json records each, the report names every table."""
    out = tmp_path / "results"
    log_path = tmp_path / "reproduce.log"
    with log_path.open("wb") as log:
        # reproduce starts children of its own: its whole tree is ended afterwards, whatever happens
        child = subprocess.Popen([sys.executable, str(SCRIPTS / "reproduce"), "--out", str(out), "--quick",
                                  "--only", *FAST_STEPS], stdout=log, stderr=subprocess.STDOUT,
                                 start_new_session=True)
        try:
            returncode = child.wait(timeout=600)      # ends on the child's exit; the bound only stops a hang
        finally:
            stop_process_tree(child)
    assert returncode == 0, log_path.read_text()
    report = (out / "report.md").read_text()
    for name in FAST_STEPS:
        summary = json.loads((out / name / "summary.json").read_text())
        assert summary["experiment"] == _step(name).script and summary["seed"] == 0
        assert f"## {_step(name).script}: `{name}`" in report
    assert [s["name"] for s in json.loads((out / "reproduce.json").read_text())["steps"]] == FAST_STEPS


def test_report_falls_back_to_the_generic_table_when_a_field_is_missing(tmp_path):
    from rovi_system.report import render_report
    run = tmp_path / "reachability"
    run.mkdir()
    (run / "summary.json").write_text(json.dumps({"experiment": "reachability", "seed": 0, "quick": True,
                                                  "results": {"side": {"max": 3}}}))
    text = render_report(tmp_path)
    assert "## reachability: `reachability`" in text and "no reachability table" in text and "| seed | 0 |" in text
