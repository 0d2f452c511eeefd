"""The workspace's architecture, checked from the files themselves.

- The layer order is written down once, in docs/DEVELOPING.md (the block after "<!-- layers -->"). Every
  workspace dependency in a package.xml must point to a strictly lower layer.
- Every workspace package that a package's Python files import (lazy imports inside functions included) or its C++
  files include must be the package itself or one of its declared dependencies, direct or transitive: nothing
  imports a package above it, or beside it without saying so.
- bullet_sim is the only door to physics: outside bullet_sim, nothing imports pybullet, except the offline LineMod
  template renderer (rovi_vision/rgb/render.py).
- No hand-written source file is over 500 lines, and no rosrun script (a node or a command) over 100.
"""
from __future__ import annotations

import ast
import re
import subprocess
import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "catkin_ws" / "src"
DEVELOPING = ROOT / "docs" / "DEVELOPING.md"
PYBULLET_ALLOWED = {"catkin_ws/src/rovi_vision/src/rovi_vision/rgb/render.py"}
MAX_SOURCE_LINES = 500
MAX_SCRIPT_LINES = 100
SOURCE_SUFFIXES = {".py", ".cpp", ".hpp", ".h", ".cc"}
DEPEND_TAGS = ("depend", "build_depend", "exec_depend", "test_depend", "build_export_depend")


def tracked_files() -> list[Path]:
    out = subprocess.run(["git", "ls-files", "catkin_ws/src", "tests", "scripts", "docs"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout.split()
    return [ROOT / p for p in out if (ROOT / p).is_file()]


def is_python_script(path: Path) -> bool:
    if path.suffix == ".py":
        return True
    if path.suffix or not path.is_file():
        return False
    with path.open("rb") as handle:
        return b"python" in handle.readline()


@lru_cache(maxsize=None)
def packages() -> dict[str, set[str]]:
    """Workspace package -> the workspace packages its package.xml depends on (any kind of dependency)."""
    xmls = {p.parent.name: p for p in SRC.glob("*/package.xml")}
    deps = {}
    for name, xml in xmls.items():
        root = ET.parse(xml).getroot()
        declared = {e.text.strip() for tag in DEPEND_TAGS for e in root.iter(tag) if e.text}
        deps[name] = declared & set(xmls)
    return deps


def closure(package: str) -> set[str]:
    seen, todo = set(), [package]
    while todo:
        for dep in packages()[todo.pop()]:
            if dep not in seen:
                seen.add(dep)
                todo.append(dep)
    return seen


def documented_layers() -> dict[str, int]:
    """``layer N: pkg, pkg`` lines in the block after ``<!-- layers -->`` in docs/DEVELOPING.md."""
    text = DEVELOPING.read_text()
    assert "<!-- layers -->" in text, f"{DEVELOPING}: no '<!-- layers -->' block"
    block = text.split("<!-- layers -->", 1)[1].split("```", 2)[1]
    layers = {}
    for line in block.splitlines():
        match = re.match(r"\s*layer\s+(\d+)\s*:\s*(.+)", line)
        if match:
            for name in re.split(r"[,\s]+", match.group(2).split("#")[0].strip()):
                if name:
                    layers[name] = int(match.group(1))
    return layers


def package_of(path: Path) -> str | None:
    rel = path.relative_to(ROOT)
    return rel.parts[2] if rel.parts[:2] == ("catkin_ws", "src") and len(rel.parts) > 3 else None


def python_imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def cpp_includes(path: Path) -> set[str]:
    return set(re.findall(r'^\s*#\s*include\s*[<"]([A-Za-z0-9_]+)/', path.read_text(), flags=re.M))


def test_every_package_has_a_documented_layer():
    layers = documented_layers()
    assert set(packages()) - set(layers) == set(), "packages missing from the layer list in docs/DEVELOPING.md"
    assert set(layers) - set(packages()) == set(), "docs/DEVELOPING.md lists packages that do not exist"


def test_package_xml_dependencies_point_down():
    layers = documented_layers()
    upward = [f"{pkg} (layer {layers[pkg]}) depends on {dep} (layer {layers[dep]})"
              for pkg, deps in packages().items() for dep in deps if layers[dep] >= layers[pkg]]
    assert upward == []


def test_imports_and_includes_follow_the_declared_dependencies():
    workspace = set(packages())
    wrong = []
    for path in tracked_files():
        pkg = package_of(path)
        if pkg is None or pkg not in workspace:
            continue
        if is_python_script(path):
            used = python_imports(path)
        elif path.suffix in SOURCE_SUFFIXES:
            used = cpp_includes(path)
        else:
            continue
        allowed = {pkg} | closure(pkg)
        for other in sorted((used & workspace) - allowed):
            wrong.append(f"{path.relative_to(ROOT)} uses {other}, which {pkg}/package.xml does not depend on")
    assert wrong == []


def test_only_bullet_sim_imports_pybullet():
    offenders = []
    for path in tracked_files():
        rel = path.relative_to(ROOT).as_posix()
        if rel.startswith("catkin_ws/src/bullet_sim/") or rel in PYBULLET_ALLOWED or not is_python_script(path):
            continue
        if "pybullet" in python_imports(path):
            offenders.append(rel)
    assert offenders == [], "physics has one door, bullet_sim"


def test_source_files_are_small():
    too_long = []
    for path in tracked_files():
        if not (path.suffix in SOURCE_SUFFIXES or is_python_script(path)):
            continue
        lines = len(path.read_text().splitlines())
        rel = path.relative_to(ROOT)
        script = len(rel.parts) > 4 and rel.parts[3] in ("scripts", "nodes")
        limit = MAX_SCRIPT_LINES if script else MAX_SOURCE_LINES
        if lines > limit:
            too_long.append(f"{rel}: {lines} lines (limit {limit})")
    assert too_long == []


@pytest.mark.parametrize("package", sorted(packages()))
def test_dependency_graph_is_acyclic(package):
    assert package not in closure(package), f"{package} depends on itself through its dependencies"
