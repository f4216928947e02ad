"""The Python path's cost: Model.depths over 10^4 conditions on 1 and 2 threads, against the
same solves called from C++ without Python in between (soilpen._soilpen._cxx_depths).

Run: PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_depths.py [REPEATS]
Prints the medians and the ratios against the targets (2 threads >= 1.8x faster than 1;
the vectorised Python call <= 2x the C++ loop). A benchmark, not a test.
"""
import os
import pathlib
import statistics
import sys
import time

import numpy as np

import soilpen
from soilpen import _soilpen

repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 5
data = pathlib.Path(__file__).resolve().parents[2] / "data"
soil = soilpen.Soil.from_file(str(data / "soils" / "dry_loose_sand.toml"))
imitator = soilpen.Imitator.from_file(str(data / "imitators" / "trainer.toml"))
model = soilpen.Model(imitator, soil.law())
rng = np.random.default_rng(20261218)
n = 10_000
velocities = rng.uniform(20.0, 80.0, n)
angles = rng.uniform(30.0, 90.0, n)


def median_seconds(f):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


one = median_seconds(lambda: model.depths(velocities, angles, cap=False, threads=1))
two = median_seconds(lambda: model.depths(velocities, angles, cap=False, threads=2))
cxx = median_seconds(lambda: _soilpen._cxx_depths(model, velocities, angles))
print(f"host: {os.uname().nodename}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}")
print(f"Model.depths, {n} rigid solves, 1 thread : {one:.3f} s ({one / n * 1e6:.1f} us/solve)")
print(f"Model.depths, {n} rigid solves, 2 threads: {two:.3f} s; speed-up {one / two:.2f}x (target >= 1.8x)")
print(f"C++ loop, same solves, 1 thread         : {cxx:.3f} s; Python/C++ {one / cxx:.3f} (target <= 2)")
