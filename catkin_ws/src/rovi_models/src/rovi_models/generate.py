"""Generator of the ROVI workcell models and world (run: ``rosrun rovi_models generate_models --help``).

For every object model it writes into ``<out>/<name>/``:
- ``model.urdf``: one link ``<name>_link`` with the inertial, primitive/convex collision shapes, OBJ
  visual meshes and pybullet contact friction; load static models with ``useFixedBase=True``
  (``model.yaml`` says which);
- ``meshes/*.obj`` (+ ``.mtl``, and the milk's ``milk_print.png``);
- ``<name>.pcd``: the model cloud, stratified samples of the outer surface (fixed seed), model frame;
- ``model.yaml``: mass, COM, inertia and where it comes from, friction, symmetry, dimensions, files.
For every sensor model: ``model.urdf`` (link + optical frame, visual body behind the lens, no
collision) and ``model.yaml`` (intrinsics, frames, rate, noise). Finally ``worlds/workcell.world``.
All parameters are in :mod:`rovi_models.specs`. The output is deterministic (same bytes every run).
The parts: :mod:`.object_models`, :mod:`.sensor_models`, :mod:`.world_sdf`; shared formatting in :mod:`.generated`.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Dict, Optional, Sequence

from .object_models import OBJECT_BUILDERS, write_object_model
from .paths import MODEL_NAMES as ALL_MODELS
from .paths import OBJECT_MODEL_NAMES as OBJECT_MODELS
from .paths import SENSOR_MODEL_NAMES as SENSOR_MODELS
from .sensor_models import write_sensor_model
from .world_sdf import world_sdf


def generate(out_dir, names: Optional[Sequence[str]] = None, world: bool = True) -> Dict[str, Dict]:
    """Write the named models (default: all) and the world into out_dir; return each model's info."""
    out_dir = Path(out_dir)
    names = list(ALL_MODELS if not names else names)
    unknown = [n for n in names if n not in ALL_MODELS]
    if unknown:
        raise ValueError(f"generate: unknown models {unknown}; known: {', '.join(ALL_MODELS)}")
    out_dir.mkdir(parents=True, exist_ok=True)
    infos = {}
    for name in names:
        if name in OBJECT_BUILDERS:
            infos[name] = write_object_model(OBJECT_BUILDERS[name](), out_dir)
        else:
            infos[name] = write_sensor_model(name, out_dir)
    if world:
        (out_dir / "worlds").mkdir(exist_ok=True)
        (out_dir / "worlds" / "workcell.world").write_text(world_sdf())
    return infos


def main(argv: Optional[Sequence[str]] = None) -> int:
    from .paths import default_models_dir
    parser = argparse.ArgumentParser(
        prog="generate_models",
        description="Generate the ROVI workcell models (URDF, OBJ meshes, textures, PCD clouds, model.yaml) "
                    "and worlds/workcell.world from the parameters in rovi_models.specs.")
    parser.add_argument("--out", type=Path, default=None,
                        help="output folder (default: the repository's models/ folder)")
    parser.add_argument("--only", action="append", choices=ALL_MODELS, metavar="NAME",
                        help=f"generate only this model (repeatable); one of: {', '.join(ALL_MODELS)}")
    parser.add_argument("--no-world", action="store_true", help="do not write worlds/workcell.world")
    args = parser.parse_args(argv)
    out_dir = args.out if args.out is not None else default_models_dir()
    infos = generate(out_dir, args.only, world=not args.no_world)
    for name, info in infos.items():
        cloud = info.get("cloud")
        extra = (f"{cloud['points']} cloud points at {cloud['spacing_m'] * 1000:.1f} mm" if cloud
                 else info["sensor_type"])
        print(f"{name:14s} {extra}")
    print(f"wrote {len(infos)} models{'' if args.no_world else ' and worlds/workcell.world'} to {out_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
