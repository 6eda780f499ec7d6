"""How accurate is an EHL response map between its nodes? Its interpolant at another map's entries.

The build's self-check compares the interpolant with N_CHECK direct solves. A second map of the
same drive and local model on other nodes (more positions, loads or speeds: e.g. the same
config with ``--set mesh.map_positions=24``) holds hundreds of direct solves off the first
map's nodes; this script evaluates the first map there
(:func:`facegear_cli.ltca.maps.cross_check`) and prints the distribution of the errors (local
approach relative to the elastic approach, friction relative: the self-check's measures, bounds
1 % and 3 %), the worst entries, and one JSON line.

Usage::

    python scripts/cross_check_maps.py MAP.h5 REFERENCE.h5 [--worst 5]

Map files are in the map cache (``--cache DIR``, ``FACEGEAR_CACHE`` or the user cache
directory) as ``ehl-maps/ehl-map-<key>.h5``; a build names its file on stderr.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from facegear_cli.ltca import cache, maps  # noqa: E402

QUANTITIES = {"local_approach": "local approach", "friction": "friction"}


def summary(errors: np.ndarray) -> dict:
    """Largest, 99th and 95th percentile and median of relative errors, in per cent."""
    pct = 100.0 * errors
    return {
        "max_pct": round(float(pct.max()), 4),
        "p99_pct": round(float(np.percentile(pct, 99)), 4),
        "p95_pct": round(float(np.percentile(pct, 95)), 4),
        "median_pct": round(float(np.median(pct)), 5),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("map", type=Path, help="the map whose interpolant is checked")
    parser.add_argument("reference", type=Path, help="the map whose entries are the truth")
    parser.add_argument("--worst", type=int, default=5, help="worst entries listed per quantity")
    opts = parser.parse_args(argv)
    try:
        rmap = cache.read_map(opts.map)
        reference = cache.read_map(opts.reference)
        result = maps.cross_check(rmap, reference)
    except (cache.MapFileError, ValueError) as exc:
        print(f"cross_check_maps: {exc}", file=sys.stderr)
        return 2
    points = result["points"]
    print(
        f"{opts.map.name}: {rmap.positions.size} positions x {rmap.loads.size} loads x "
        f"{rmap.speeds.size} speeds, at {points.shape[0]} converged entries of "
        f"{opts.reference.name} ({reference.positions.size} x {reference.loads.size} x "
        f"{reference.speeds.size})"
    )
    out = {"map": str(opts.map), "reference": str(opts.reference), "entries": points.shape[0]}
    for name, label in QUANTITIES.items():
        errors = result[name]
        stats = summary(errors)
        out[name] = stats
        print(
            f"  {label}: max {stats['max_pct']:.3f} %, p99 {stats['p99_pct']:.3f} %, "
            f"p95 {stats['p95_pct']:.3f} %, median {stats['median_pct']:.4f} % "
            f"(self-check bound {100 * maps.CHECK_BOUNDS[name]:g} %)"
        )
        for k in np.argsort(-errors)[: opts.worst]:
            angle, load, speed = points[k]
            print(
                f"    {100 * errors[k]:.3f} % at {angle - rmap.pitch_angle:+.4f} rad from the "
                f"pitch point, {load:.5g} N, {speed * 30 / math.pi:.5g} rpm"
            )
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
