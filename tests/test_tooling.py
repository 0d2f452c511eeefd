"""The workspace as ROS tools see it (issue 14, item 7): every launch argument documented (roslaunch --ros-args),
every rostest registered (catkin run_tests), real package metadata (catkin_pkg), the pip-only dependencies checked
(scripts/setup --check, rosdep's view of them)."""
from __future__ import annotations

import importlib
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from importlib import metadata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "catkin_ws" / "src"
PACKAGES = sorted(p.parent for p in SRC.glob("*/package.xml"))
LAUNCH_FILES = sorted(SRC.glob("*/launch/**/*.launch")) + sorted(SRC.glob("*/test/**/*.launch"))
TEST_FILES = sorted(SRC.glob("*/test/**/*.test"))
PLACEHOLDER = re.compile(r"example\.(com|org|net)|@localhost|todo|fixme|changeme|user@|your[._ ]", re.IGNORECASE)


def test_the_workspace_has_what_these_tests_walk():
    assert len(PACKAGES) >= 10 and LAUNCH_FILES and TEST_FILES


def declared_args(element):
    """The <arg> declarations of a launch tree: every <arg> but those inside an <include> (which pass values)."""
    for child in element:
        if child.tag == "arg":
            yield child
        elif child.tag != "include":
            yield from declared_args(child)


def test_declared_args_skip_include_values():
    root = ET.fromstring('<launch><arg name="a" doc="x"/><group><arg name="b"/></group>'
                         '<include file="f"><arg name="c" value="1"/></include></launch>')
    assert [a.get("name") for a in declared_args(root)] == ["a", "b"]


@pytest.mark.parametrize("path", LAUNCH_FILES + TEST_FILES, ids=lambda p: str(p.relative_to(SRC)))
def test_every_launch_argument_has_a_doc(path):
    """roslaunch --ros-args lists each declared <arg> with its doc=; an argument without one is undocumented."""
    undocumented = [a.get("name") for a in declared_args(ET.parse(path).getroot())
                    if not (a.get("doc") or "").strip()]
    assert not undocumented, f"{path.relative_to(SRC)}: <arg> without doc=: {undocumented}"


def _registered_rostests(cmakelists: Path) -> set:
    """The .test files that add_rostest(...) names in a CMakeLists.txt (comments stripped)."""
    text = re.sub(r"#[^\n]*", "", cmakelists.read_text())
    return {Path(m.group(1)).as_posix() for m in re.finditer(r"add_rostest\s*\(\s*([^\s)]+)", text)}


@pytest.mark.parametrize("path", TEST_FILES, ids=lambda p: str(p.relative_to(SRC)))
def test_every_rostest_is_registered(path):
    """catkin run_tests runs only what add_rostest registers (scripts/test runs every .test regardless)."""
    package = SRC / path.relative_to(SRC).parts[0]
    cmakelists = package / "CMakeLists.txt"
    rel = path.relative_to(package).as_posix()
    assert rel in _registered_rostests(cmakelists), f"{cmakelists.relative_to(SRC)}: no add_rostest({rel})"


def test_registered_rostests_exist():
    for package in PACKAGES:
        for rel in _registered_rostests(package / "CMakeLists.txt"):
            assert (package / rel).is_file(), f"{package.name}/CMakeLists.txt registers a missing {rel}"


@pytest.mark.parametrize("package", PACKAGES, ids=lambda p: p.name)
def test_package_metadata_is_real(package):
    """catkin_pkg parses it; maintainers with a name and a real e-mail, a licence, a description of the package."""
    from catkin_pkg.package import parse_package
    pkg = parse_package(str(package / "package.xml"))
    assert pkg.name == package.name
    assert pkg.maintainers, f"{package.name}: no <maintainer>"
    for person in pkg.maintainers + pkg.authors:
        assert person.name.strip() and not PLACEHOLDER.search(person.name), f"{package.name}: {person.name!r}"
        if person.email is None:
            assert person not in pkg.maintainers, f"{package.name}: maintainer {person.name!r} without e-mail"
            continue
        assert re.fullmatch(r"[^@\s]+@[^@\s]+\.[a-z]{2,}", person.email), f"{package.name}: e-mail {person.email!r}"
        assert not PLACEHOLDER.search(person.email), f"{package.name}: placeholder e-mail {person.email!r}"
    assert pkg.licenses and all(lic.strip() and not PLACEHOLDER.search(lic) for lic in pkg.licenses), \
        f"{package.name}: licence {pkg.licenses!r}"
    description = " ".join(pkg.description.split())
    assert len(description) >= 40 and not PLACEHOLDER.search(description), \
        f"{package.name}: description {description!r}"
    assert description != f"The {package.name} package", f"{package.name}: catkin_create_pkg's description"


# distributions whose module name neither their name nor their metadata gives (pin installs under cmeel.prefix)
IMPORT_NAMES = {"pin": "pinocchio"}


def _requirements():
    pins = []
    for line in (ROOT / "requirements.txt").read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, _, version = line.partition("==")
            pins.append((name, version))
    return pins


@pytest.mark.parametrize("name,version", _requirements(), ids=lambda v: str(v))
def test_every_pinned_requirement_is_installed_and_importable(name, version):
    """The pip-only dependencies, which rosdep cannot see: pinned (name==version), installed at that version, and
    the distribution's module (IMPORT_NAMES, else its name with '-' as '_', or its one top-level module) imports."""
    assert name and version, "requirements.txt: every line is a name==version pin"
    assert metadata.version(name) == version, f"{name}: installed {metadata.version(name)}, pinned {version}"
    module = IMPORT_NAMES.get(name, name.lower().replace("-", "_"))
    top_level = (metadata.distribution(name).read_text("top_level.txt") or "").split()
    if top_level and module not in top_level:
        assert len(top_level) == 1, f"{name}: which of {top_level} is its module?"
        module = top_level[0]
    importlib.import_module(module)


def _check(root: Path):
    return subprocess.run(["bash", str(root / "scripts" / "setup"), "--check"], stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, timeout=300, cwd=root)


def test_setup_check_passes_here():
    completed = _check(ROOT)
    assert completed.returncode == 0, completed.stdout
    assert "check: all" in completed.stdout


def test_setup_check_names_what_is_missing(tmp_path):
    """A copy of the set-up with a missing Debian package, a missing pip package and a wrong pin: exit 1, each
    named; nothing is installed (it only checks)."""
    (tmp_path / "scripts").mkdir()
    shutil.copy(ROOT / "scripts" / "setup", tmp_path / "scripts" / "setup")
    (tmp_path / ".venv").symlink_to((ROOT / ".venv").resolve())
    (tmp_path / "apt-packages.txt").write_text("# comment\ncmake\nrovi-no-such-debian-package\n")
    numpy_version = metadata.version("numpy")
    (tmp_path / "requirements.txt").write_text(f"numpy=={numpy_version}\nrovi-no-such-pip-package==1.0\n"
                                               "scipy==0.0.1\n")
    completed = _check(tmp_path)
    assert completed.returncode == 1, completed.stdout
    lines = completed.stdout.splitlines()
    assert "missing apt package: rovi-no-such-debian-package (apt-packages.txt)" in lines, completed.stdout
    assert "missing pip package: rovi-no-such-pip-package==1.0 (requirements.txt:2)" in lines, completed.stdout
    assert f"pip package scipy is {metadata.version('scipy')}, requirements.txt:3 pins 0.0.1" in lines
    assert not any("numpy" in line or "cmake" in line for line in lines), completed.stdout
