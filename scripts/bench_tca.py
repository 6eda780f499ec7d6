"""Benchmark the unloaded TCA of the paper's Table 1 drive (one JSON line on stdout).

The drive is configs/paper_table1.yaml. Figures: first call (includes numba compilation or cache
load), warm TCA at 200 angles (median of repeats, target < 1 s), warm face-width limits (target
< 0.2 s), peak memory, platform.
"""

from __future__ import annotations

import json
import math
import platform
import resource
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    t0 = time.perf_counter()
    from facegear_cli.config import load_config
    from facegear_cli.geometry import face_width_limits, tca
    from facegear_cli.sweep.build import face_gear_design

    design = face_gear_design(load_config(ROOT / "configs" / "paper_table1.yaml"))
    speed = 3000.0 * 2.0 * math.pi / 60.0
    path = tca(design, pinion_speed=speed, n_angles=200)
    first = time.perf_counter() - t0
    times = []
    for _ in range(7):
        start = time.perf_counter()
        path = tca(design, pinion_speed=speed, n_angles=200)
        times.append(time.perf_counter() - start)
    limit_times = []
    for _ in range(7):
        start = time.perf_counter()
        face_width_limits(design)
        limit_times.append(time.perf_counter() - start)
    peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(
        json.dumps(
            {
                "benchmark": "tca",
                "n_angles": 200,
                "first_call_s": round(first, 4),
                "tca_warm_median_s": round(float(np.median(times)), 5),
                "tca_warm_min_s": round(float(np.min(times)), 5),
                "limits_warm_median_s": round(float(np.median(limit_times)), 5),
                "newton_iterations_max": int(path.iterations.max()),
                "contact_ratio": round(path.contact_ratio, 6),
                "converged": path.converged,
                "peak_memory_mib": round(peak_kib / 1024.0, 1),
                "python": sys.version.split()[0],
                "machine": platform.machine(),
                "processor": platform.processor() or platform.machine(),
                "system": platform.platform(),
            }
        )
    )


if __name__ == "__main__":
    main()
