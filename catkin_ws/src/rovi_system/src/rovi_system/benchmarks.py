"""The benchmark suite behind ``rosrun rovi_system benchmarks --out DIR``: every section's rows, ours beside the
peer measured in the same run, into one table (DIR/summary.json and DIR/table.md) with the load average at the start
and the end of each section.

Sections (each a function of the config returning (rows, checks), the rows with ``as_dict()``/``ratio``):
  dynamics    ur5_dynamics' M, g, C qd, RNEA (one call, out=, together, batches) beside Pinocchio
  kinematics  ur5_dynamics' FK and IK (one call, batch) beside ur_analytic_ik
``run(sections, config) -> dict`` (the summary); ``markdown(summary) -> str``; ``main(argv) -> exit status``.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from importlib import metadata
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence

from ur5_dynamics import peer_benchmark

SECTIONS: Dict[str, Callable] = {
    "dynamics": peer_benchmark.dynamics_rows,
    "kinematics": peer_benchmark.kinematics_rows,
}


def _load() -> List[float]:
    return [round(x, 2) for x in os.getloadavg()]


def _version(distribution: str) -> Optional[str]:
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return None


def run(sections: Sequence[str], config: peer_benchmark.Config, command: str = "") -> Dict:
    """Run the sections in order; the summary (summary.json's content)."""
    unknown = [name for name in sections if name not in SECTIONS]
    if unknown:
        raise ValueError(f"benchmarks: unknown section(s) {unknown}, known: {sorted(SECTIONS)}")
    config.check()
    summary = {
        "command": command, "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "config": vars(config), "load_average_start": _load(), "cpu_count": os.cpu_count(),
        "machine": platform.machine(), "python": sys.version.split()[0],
        "versions": {name: _version(name) for name in ("numpy", "pin", "ur-analytic-ik")},
        "sections": {}, "rows": [],
    }
    for name in sections:
        load_start = _load()
        rows, checks = SECTIONS[name](config)
        summary["sections"][name] = {"load_average_start": load_start, "load_average_end": _load(),
                                     "checks": checks}
        summary["rows"] += [row.as_dict() for row in rows]
    summary["load_average_end"] = _load()
    return summary


def _us(value: Optional[float]) -> str:
    return "–" if value is None else (f"{value:.2f}" if value < 100 else f"{value:.0f}")


def markdown(summary: Dict) -> str:
    """The table: one row per call, ours and the peer's medians and the ratio ours / peer."""
    lines = [f"# Benchmarks ({summary['started_utc']})", "",
             f"`{summary['command']}` on {summary['cpu_count']} cores, load average (1, 5, 15 min) "
             f"{summary['load_average_start']} at the start, {summary['load_average_end']} at the end; "
             f"medians over {summary['config']['repeats']} repeats, ours and the peer interleaved.", "",
             "| section | what | ours | µs | peer | µs | ours ÷ peer |", "|---|---|---|---|---|---|---|"]
    for row in summary["rows"]:
        ratio = row["ratio_ours_over_peer"]
        lines.append(f"| {row['section']} | {row['name']} ({row['unit']}) | `{row['ours']}` | {_us(row['ours_us'])} "
                     f"| {row['peer']} | {_us(row['peer_us'])} | {'–' if ratio is None else f'{ratio:.2f}'} |")
    lines.append("")
    for name, section in summary["sections"].items():
        lines.append(f"- {name}: load {section['load_average_start']} → {section['load_average_end']}; checks "
                     f"`{json.dumps(section['checks'])}`")
    return "\n".join(lines) + "\n"


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="benchmarks", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, type=Path, help="output folder (summary.json, table.md)")
    parser.add_argument("--only", nargs="+", choices=sorted(SECTIONS), default=list(SECTIONS),
                        help="the sections to run (default: all)")
    defaults = peer_benchmark.Config()
    parser.add_argument("--seed", type=int, default=defaults.seed, help="random states (default %(default)s)")
    parser.add_argument("--repeats", type=int, default=defaults.repeats, help="timing repeats per row (median)")
    parser.add_argument("--number", type=int, default=defaults.number, help="calls per repeat, one-call rows")
    parser.add_argument("--batch", type=int, default=defaults.batch, help="states in the batch rows")
    args = parser.parse_args(argv)
    config = peer_benchmark.Config(args.seed, args.repeats, args.number, args.batch)
    try:
        config.check()
        args.out.mkdir(parents=True, exist_ok=True)
        probe = args.out / ".write_test"
        probe.write_text("")
        probe.unlink()
    except ValueError as error:
        parser.error(str(error))
    except OSError as error:
        parser.error(f"--out {args.out}: cannot write there ({error})")
    command = "rosrun rovi_system benchmarks " + " ".join(sys.argv[1:] if argv is None else list(argv))
    summary = run(args.only, config, command.strip())
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    table = markdown(summary)
    (args.out / "table.md").write_text(table, encoding="utf-8")
    print(table, end="")
    return 0
