"""Reproduce the two bifurcation studies of the reference paper (§3, Figs. 11 and 12).

Runs ``configs/speed.yaml`` (pinion speed 1000-9000 rpm, Fig. 11) and ``configs/stiffness.yaml``
(pinion support stiffness 5e8-2e9 N/m at 3000 rpm, Fig. 12) through the sweep pipeline, prints for
each the motion regimes the tool found next to the paper's §3 statements, and writes the two
bifurcation figures (``facegear plot --kind bifurcation``) and the result files.

For every range the paper names, the table gives the paper's class and the classes of the sweep
points inside that range (counts), then the tool's own contiguous regimes (``facegear info``).
This is a script, not a test: it states agreement and disagreement, it asserts nothing.

Usage::

    python scripts/reproduce_paper.py [-o OUTDIR] [--points N] [--jobs J] [--only speed|stiffness]
                                      [--set key=value ...]

``--points`` coarsens both sweeps (default: the configs' 161 and 151 points), ``--set`` applies
overrides to both (e.g. ``--set dynamics.transmission_error_um=30``, the setting of
docs/reading-results.md where the model shows all four kinds of motion).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

from facegear_cli.config import load_config
from facegear_cli.io.sweep_file import read_sweep
from facegear_cli.plot import plot_result
from facegear_cli.sweep.regimes import regimes
from facegear_cli.sweep.runner import plan_sweep, run_sweep

ROOT = Path(__file__).resolve().parents[1]
INF = float("inf")

#: The paper's §3 statements per study: (config, figure, units, [(start, stop, class)], remark).
#: Ranges as printed in §3.1 and §3.2.
STUDIES = {
    "speed": (
        "configs/speed.yaml",
        "Fig. 11",
        "rpm",
        [
            (-INF, 4000.0, "period-1"),
            (4000.0, 4800.0, "chaotic"),
            (4800.0, 7600.0, "period-1"),
            (7600.0, 8800.0, "period-2"),
        ],
        "§3.1 also names quasi-periodic motion somewhere in 1000-9000 rpm without a range.",
    ),
    "stiffness": (
        "configs/stiffness.yaml",
        "Fig. 12",
        "N/m",
        [
            (-INF, 9.3e8, "period-1"),
            (9.3e8, 9.6e8, "period-2"),
            (9.6e8, 1.27e9, "period-1"),
            (1.27e9, 1.5e9, "chaotic"),
            (1.5e9, INF, "period-1"),
        ],
        "§3.2: pinion support stiffness at 3000 rpm.",
    ),
}


def _fmt(value: float) -> str:
    if value in (-INF, INF):
        return "..."
    return f"{value:g}"


def _in_range(p: float, start: float, stop: float) -> bool:
    """Half-open [start, stop): "below 4000", "from 4000 to 4800", ... share no point."""
    return start <= p < stop


def _classes(data: dict) -> list[str]:
    out = []
    for status, motion in zip(data["status"], data["motion"], strict=True):
        status, motion = str(status), str(motion)
        out.append(motion if status in ("ok", "not_converged") else status.split(":")[0])
    return out


def compare(name: str, data: dict) -> list[str]:
    """Lines of the comparison table of one study."""
    _, figure, units, ranges, remark = STUDIES[name]
    parameter = [float(v) for v in data["parameter"]]
    classes = _classes(data)
    key = data.get("attrs", {}).get("sweep_key", "")
    lines = [
        f"{name} sweep ({figure}), parameter {key} [{units}]",
        f"  {'paper range [start, stop)':<26} {'paper':<15} {'tool (points per class)':<48} agree",
    ]
    n_agree = n_total = 0
    for start, stop, paper in ranges:
        inside = [c for p, c in zip(parameter, classes, strict=True) if _in_range(p, start, stop)]
        counts = Counter(inside)
        found = ", ".join(f"{c} x{n}" for c, n in counts.most_common()) or "(no points)"
        share = counts.get(paper, 0) / len(inside) if inside else float("nan")
        n_agree += counts.get(paper, 0)
        n_total += len(inside)
        lines.append(
            f"  {_fmt(start) + ' - ' + _fmt(stop):<26} {paper:<15} {found:<48} {share:.0%}"
        )
    lines.append(f"  points in the paper's class: {n_agree}/{n_total}")
    lines.append(f"  note: {remark}")
    lines.append("  tool regimes (facegear info):")
    for r in regimes(data["parameter"], data["motion"], data["status"]):
        span = f"{_fmt(r.start)} - {_fmt(r.stop)} {units}"
        lines.append(f"    {span}: {r.motion} ({r.points} points)")
    return lines


def run_study(name: str, outdir: Path, points: int | None, jobs: int, overrides: list[str]):
    """Run one study's sweep; return (result path, figure path, data, seconds)."""
    config_path = ROOT / STUDIES[name][0]
    sets = list(overrides)
    if points is not None:
        sets.append(f"sweep.points={points}")
    config = load_config(config_path, sets)
    plan = plan_sweep(config, source=str(config_path))
    result = outdir / f"{name}.h5"
    if result.exists():
        result.unlink()
    start = time.perf_counter()
    run_sweep(plan, result, jobs=jobs)
    seconds = time.perf_counter() - start
    figure = outdir / f"{name}_bifurcation.png"
    plot_result(result, figure, kind="bifurcation")
    return result, figure, read_sweep(result), seconds


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "-o",
        "--outdir",
        type=Path,
        default=Path("/tmp/facegear_paper"),
        help="directory for the result files and figures (outside the repo)",
    )
    parser.add_argument(
        "--points",
        type=int,
        default=None,
        help="points per sweep (default: the configs' 161 and 151)",
    )
    parser.add_argument("--jobs", type=int, default=2, help="parallel workers")
    parser.add_argument("--only", choices=sorted(STUDIES), default=None, help="run one study")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override applied to both sweeps",
    )
    opts = parser.parse_args(argv)
    opts.outdir.mkdir(parents=True, exist_ok=True)
    names = [opts.only] if opts.only else list(STUDIES)
    report = []
    for name in names:
        result, figure, data, seconds = run_study(
            name, opts.outdir, opts.points, opts.jobs, opts.overrides
        )
        report += compare(name, data)
        report.append(f"  wrote {result} and {figure} ({seconds:.0f} s)")
        report.append("")
    if opts.overrides:
        report.append("overrides: " + " ".join(opts.overrides))
    print("\n".join(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
