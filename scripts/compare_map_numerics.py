"""How accurate are the EHL solves of the LTCA maps? Their numerics against the automatic rule.

For positions along the Table 1 path (approach end to recess end), pinion speeds and pair loads
(fractions of the static single-pair load F_s), solves each contact twice with the same
physics: with the maps' numerics (:func:`facegear_cli.ltca.maps.ehl_numerics` at
``--grid``, default the configs' 65) and with the EHL solver's automatic rule refined until the
central film's estimated discretization error is below 2% (``facegear ehl`` without
``numerics.grid``/``domain``: the reference). Prints a table and one JSON line with the largest
errors: local approach (elastic approach minus central film, Eq. 26) relative to the elastic
approach (what the mesh compliance sees), central film and friction relative.

Usage::

    python scripts/compare_map_numerics.py [--config configs/speed.yaml] [--grid 65] [--thermal]
        [--positions 0,6,12,18,23] [--rpm 1000,3000,9000] [--loads 0.05,0.47,3]

Isothermal by default (the reference refines to 257 x 129 or 513 x 257 nodes: about a second
per contact; with ``--thermal`` 10-50 s).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from facegear_cli.config import load_config  # noqa: E402
from facegear_cli.ehl import EhlNumerics, solve_contact  # noqa: E402
from facegear_cli.ltca import maps, problem  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=str(ROOT / "configs" / "speed.yaml"))
    parser.add_argument("--grid", default="65", help="maps' numerics.ehl_grid (or 'auto')")
    parser.add_argument("--thermal", action="store_true")
    parser.add_argument("--positions", default="0,6,12,18,23")
    parser.add_argument("--rpm", default="1000,3000,9000")
    parser.add_argument("--loads", default="0.05,0.47,3", help="pair loads / F_s")
    opts = parser.parse_args()
    grid = opts.grid if opts.grid == maps.AUTO else int(opts.grid)
    spec = problem.map_spec(load_config(opts.config))
    path = problem._contact_path(spec.design)
    angles, _ = maps.map_positions(path, spec.n_positions)
    rows, worst = [], {"local_approach": 0.0, "central_film": 0.0, "friction": 0.0}
    start = time.perf_counter()
    print("pos    rpm  F/Fs  d_local    d_film    d_mu  ref grid  conv  ref", file=sys.stderr)
    for i in (int(v) for v in opts.positions.split(",")):
        geometry = maps._column_geometry(path, spec.design, [angles[i]])[0]
        for rpm in (float(v) for v in opts.rpm.split(",")):
            for fraction in (float(v) for v in opts.loads.split(",")):
                load = fraction * spec.static_load
                contact = maps._contact(
                    geometry, load, rpm * math.pi / 30.0, spec.pinion, spec.face_gear
                )
                numerics = maps.ehl_numerics(contact, spec.lubricant, grid, opts.thermal)
                got = solve_contact(contact, spec.lubricant, numerics)
                ref = solve_contact(contact, spec.lubricant, EhlNumerics(thermal=opts.thermal))
                local = (
                    (got.elastic_approach - got.central_film_thickness)
                    - (ref.elastic_approach - ref.central_film_thickness)
                ) / ref.elastic_approach
                film = got.central_film_thickness / ref.central_film_thickness - 1.0
                mu = got.friction_coefficient / ref.friction_coefficient - 1.0
                for name, value in (("local_approach", local), ("central_film", film),
                                    ("friction", mu)):  # fmt: skip
                    worst[name] = max(worst[name], abs(value))
                shape = "x".join(map(str, ref.grids[-1]))
                rows.append(
                    f"{i:3d} {rpm:6.0f} {fraction:5.2f} {local:+8.2%} {film:+8.1%} {mu:+8.1%} "
                    f"{shape:>8} {got.converged!s:>5} {ref.converged!s:>5}"
                )
                print(rows[-1], file=sys.stderr, flush=True)
    record = {
        "benchmark": "map_numerics",
        "grid": opts.grid,
        "thermal": opts.thermal,
        "contacts": len(rows),
        "max_error": worst,
        "wall_s": round(time.perf_counter() - start, 1),
    }
    print(json.dumps(record))


if __name__ == "__main__":
    main()
