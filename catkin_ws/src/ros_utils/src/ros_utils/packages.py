"""Where a catkin package's files are: its source folder in a devel space, its share folder when installed."""
from __future__ import annotations

from pathlib import Path
from typing import Iterable


def package_root(package: str, module_path: Iterable[str], marker: str) -> Path:
    """The folder of ``package`` that holds ``package.xml`` and the sub-folder ``marker`` (e.g. "urdf").

    ``module_path`` is the package module's ``__path__``: in a devel space catkin's generated ``__init__.py``
    exec's the source file, so ``__file__`` does not point at the source tree while ``__path__`` lists
    ``src/<package>``. An installed package is found through rospkg instead.
    """
    for entry in module_path:
        root = Path(entry).resolve().parents[1]
        if (root / "package.xml").is_file() and (root / marker).is_dir():
            return root
    import rospkg  # pylint: disable=import-outside-toplevel  (only the install space needs it)
    return Path(rospkg.RosPack().get_path(package))
