"""The generator: deterministic output equal to the committed models/, a CLI with --help, and its parts."""
import filecmp
import math
import subprocess
import sys

import numpy as np
import pytest

import rovi_models
from rovi_models import generate
from rovi_models.mesh import Box, Revolved, shell_mesh_properties, solid_mesh_properties, Mesh
from rovi_models.pcd import read_pcd, write_pcd


def _tree(folder):
    """Generated files under folder (the hand-written README.md aside)."""
    return sorted(p.relative_to(folder) for p in folder.rglob("*") if p.is_file() and p.name != "README.md")


def test_generator_is_deterministic_and_matches_the_committed_models(tmp_path):
    generate.generate(tmp_path)
    committed = rovi_models.default_models_dir()
    assert _tree(tmp_path) == _tree(committed)
    different = [str(rel) for rel in _tree(tmp_path) if not filecmp.cmp(tmp_path / rel, committed / rel, shallow=False)]
    assert not different, f"regenerate with `rosrun rovi_models generate_models`: {different}"


def test_the_generator_builds_exactly_the_listed_models():
    from rovi_models.object_models import OBJECT_BUILDERS
    from rovi_models.sensor_models import SENSOR_SPECS
    assert tuple(OBJECT_BUILDERS) + tuple(SENSOR_SPECS) == rovi_models.MODEL_NAMES == generate.ALL_MODELS


def test_models_folder_is_small():
    total = sum(p.stat().st_size for p in rovi_models.default_models_dir().rglob("*") if p.is_file())
    assert total < 4e6


def test_cli_help_and_errors(tmp_path):
    run = [sys.executable, "-m", "rovi_models.generate"]
    helped = subprocess.run(run + ["--help"], capture_output=True, text=True, timeout=600)
    assert helped.returncode == 0 and "--out" in helped.stdout and "--only" in helped.stdout
    bad = subprocess.run(run + ["--only", "spoon", "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert bad.returncode == 2 and "invalid choice" in bad.stderr
    done = subprocess.run(run + ["--only", "milk", "--no-world", "--out", str(tmp_path)], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "milk" / "model.urdf").is_file() and not (tmp_path / "worlds").exists()
    with pytest.raises(ValueError, match="unknown models"):
        generate.generate(tmp_path, ["spoon"])


def test_mass_properties_against_closed_forms():
    box = Box((0, 0, 0), (0.1, 0.2, 0.3)).volume_properties()
    mesh_box = solid_mesh_properties(Mesh.concat([p.mesh() for p in Box((0, 0, 0), (0.1, 0.2, 0.3)).patches()]))
    assert mesh_box.mass_kg == pytest.approx(0.006)
    assert np.allclose(mesh_box.com_m, (0.05, 0.1, 0.15)) and np.allclose(mesh_box.inertia_kgm2, box.inertia_kgm2)
    r, h = 0.04, 0.2
    cylinder = Revolved([(0, 0), (r, 0), (r, h), (0, h)])
    solid = cylinder.volume_properties()
    assert solid.mass_kg == pytest.approx(math.pi * r * r * h, rel=1e-4)
    m = solid.mass_kg
    assert np.allclose(np.diag(solid.inertia_kgm2), [m * (3 * r * r + h * h) / 12] * 2 + [m * r * r / 2], rtol=1e-4)
    # Open tube (side wall only) as a shell: izz = m r², ixx = m (r²/2 + h²/12).
    tube = shell_mesh_properties(Revolved([(0, 0), (r, 0), (r, h), (0, h)], 512).patches()[1].mesh())
    assert tube.mass_kg == pytest.approx(2 * math.pi * r * h, rel=1e-4)
    a = tube.mass_kg
    assert np.allclose(np.diag(tube.inertia_kgm2), [a * (r * r / 2 + h * h / 12)] * 2 + [a * r * r], rtol=1e-4)


def test_pcd_round_trip_and_errors(tmp_path):
    points = np.random.default_rng(3).normal(size=(100, 3))
    for binary in (True, False):
        path = tmp_path / f"c{binary}.pcd"
        write_pcd(path, points, binary=binary)
        assert np.allclose(read_pcd(path), points, atol=1e-6)
    with pytest.raises(ValueError, match="expected an"):
        write_pcd(tmp_path / "x.pcd", points[:, :2])
    with pytest.raises(ValueError, match="NaN"):
        write_pcd(tmp_path / "x.pcd", np.full((2, 3), np.nan))
    truncated = tmp_path / "t.pcd"
    truncated.write_bytes((tmp_path / "cTrue.pcd").read_bytes()[:-10])
    with pytest.raises(ValueError, match="truncated"):
        read_pcd(truncated)
    compressed = tmp_path / "z.pcd"
    compressed.write_text("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
                          "POINTS 1\nDATA binary_compressed\n")
    with pytest.raises(ValueError, match="not supported"):
        read_pcd(compressed)
    with pytest.raises(ValueError, match="lacks"):
        read_pcd(tmp_path / "cTrue.pcd", fields=("x", "rgb"))
    with pytest.raises(ValueError, match="cannot read"):
        read_pcd(tmp_path / "missing.pcd")


def test_pcd_reader_reads_pcl_style_ascii_with_extra_fields(tmp_path):
    path = tmp_path / "pcl.pcd"
    path.write_text("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
                    "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
                    "0.1 0.2 0.3 4278190080\nnan nan nan 0\n1 2 3 16711680\n")
    assert np.allclose(read_pcd(path), [[0.1, 0.2, 0.3], [1, 2, 3]])
