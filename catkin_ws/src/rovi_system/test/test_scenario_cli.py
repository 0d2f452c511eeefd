"""End to end: `rosrun rovi_system pick_and_place` refuses an impossible scenario with exit 2 and the message,
before anything starts: no --out folder is created, and one that holds results is left byte for byte."""
import hashlib
import shutil
import subprocess
from pathlib import Path

import pytest

from ros_utils.testing import stop_process_tree

pytestmark = pytest.mark.skipif(shutil.which("rosrun") is None, reason="rosrun is not on PATH (source scripts/env.sh)")

BASE = "object: milk\npick: {x: 0.4, y: 1.05, yaw: 0.0}\nplace: {x: 0.7, y: 0.1}\nseed: 1\n"


def run_pick_and_place(*args) -> subprocess.CompletedProcess:
    child = subprocess.Popen(["rosrun", "rovi_system", "pick_and_place", *map(str, args)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = child.communicate(timeout=300)    # generous: it ends on the refusal (~4 s, the imports)
    finally:
        stop_process_tree(child)
    return subprocess.CompletedProcess(child.args, child.returncode, out, err)


def digest(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_an_obstacle_on_the_pick_pose_is_exit_2_and_creates_nothing(tmp_path):
    scenario = tmp_path / "blocked.yaml"
    scenario.write_text(BASE + "obstacles:\n  - {name: mug2, model: mug, xyz: [0.42, 1.06, 0.74]}\n")
    out = tmp_path / "D"
    done = run_pick_and_place("--out", out, "--scenario", scenario, "--trials", "1")
    assert done.returncode == 2, done.stderr
    assert f"{scenario}: field 'obstacles[0].xyz': mug2 overlaps the milk at the pick pose" in done.stderr
    assert "Traceback" not in done.stderr
    assert not out.exists()


def test_a_path_as_obstacle_name_is_exit_2_and_leaves_results_alone(tmp_path):
    scenario = tmp_path / "passwd.yaml"
    scenario.write_text(BASE + "obstacles:\n  - {name: ../../etc/passwd, model: mug, xyz: [0.3, 0.3, 0.74]}\n")
    out = tmp_path / "D"
    out.mkdir()
    (out / "trials.csv").write_text("scenario,trial\npick_location_1,0\n")
    (out / "campaign.json").write_text("{}\n")
    before = digest(out)
    for extra in ([], ["--resume"]):
        done = run_pick_and_place("--out", out, "--scenario", scenario, "--trials", "1", *extra)
        assert done.returncode == 2, done.stderr
        assert f"{scenario}: field 'obstacles[0].name': '../../etc/passwd'" in done.stderr
        assert "not a valid name" in done.stderr and "Traceback" not in done.stderr
        assert digest(out) == before
