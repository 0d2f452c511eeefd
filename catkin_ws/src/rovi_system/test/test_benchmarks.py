"""rosrun rovi_system benchmarks on a tiny run: summary.json and table.md with the load average, every row once,
bad input is exit 2 naming it. (No timing asserted.)"""
import json
import subprocess
import sys

import pytest

from rovi_system import benchmarks


def test_tiny_run_writes_summary_and_table(tmp_path, capsys):
    argv = ["--out", str(tmp_path), "--repeats", "1", "--number", "3", "--batch", "10", "--seed", "2"]
    assert benchmarks.main(argv) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    table = (tmp_path / "table.md").read_text()
    assert capsys.readouterr().out == table
    assert summary["config"] == {"seed": 2, "repeats": 1, "number": 3, "batch": 10}
    assert len(summary["load_average_start"]) == 3 and len(summary["load_average_end"]) == 3
    assert set(summary["sections"]) == {"dynamics", "kinematics"}
    for section in summary["sections"].values():
        assert len(section["load_average_start"]) == 3 and section["checks"]
    names = [(row["section"], row["name"]) for row in summary["rows"]]
    assert len(names) == len(set(names))
    assert ("dynamics", "RNEA, one call") in names and ("kinematics", "IK batch of 10, per pose") in names
    for row in summary["rows"]:
        assert f"| {row['section']} | {row['name']} ({row['unit']}) |" in table
    assert "load average" in table and summary["command"].startswith("rosrun rovi_system benchmarks --out")


def test_only_one_section(tmp_path):
    argv = ["--out", str(tmp_path), "--only", "kinematics", "--repeats", "1", "--number", "2", "--batch", "4"]
    assert benchmarks.main(argv) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert {row["section"] for row in summary["rows"]} == {"kinematics"}


@pytest.mark.parametrize("argv, message", [
    (["--repeats", "0"], "repeats >= 1"),
    (["--batch", "1"], "batch >= 2"),
    (["--only", "planets"], "invalid choice"),
])
def test_bad_input_is_exit_2(tmp_path, argv, message, capsys):
    with pytest.raises(SystemExit) as stop:
        benchmarks.main(["--out", str(tmp_path)] + argv)
    assert stop.value.code == 2 and message in capsys.readouterr().err


def test_unwritable_out_is_exit_2(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    completed = subprocess.run([sys.executable, "-c", "import sys; from rovi_system.benchmarks import main; "
                                "sys.exit(main(sys.argv[1:]))", "--out", str(blocker / "sub")],
                               capture_output=True, text=True, timeout=60)
    assert completed.returncode == 2 and "--out" in completed.stderr


def test_unknown_section_in_run():
    with pytest.raises(ValueError, match="unknown section"):
        benchmarks.run(["planets"], benchmarks.peer_benchmark.Config())
