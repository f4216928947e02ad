"""Depths of the charge x firing-angle grid of the default trainer in the default soil.

Run with the module on the path: PYTHONPATH=build/python /usr/bin/python3 docs/examples/depth_grid.py
"""
import pathlib

import soilpen

data = pathlib.Path(__file__).resolve().parents[2] / "data"
soil = soilpen.Soil.from_file(str(data / "soils" / "dry_loose_sand.toml"))
imitator = soilpen.Imitator.from_file(str(data / "imitators" / "trainer.toml"))
rows = soilpen.table(str(data / "charges.toml"), [45.0, 60.0, 80.0], [soil], imitator)

angles = sorted({r["firing_angle_deg"] for r in rows})
charges = list(dict.fromkeys(r["charge"] for r in rows))
print("depth (m) by charge and firing angle, cap on")
print(f"{'charge':>10}" + "".join(f"{a:>9.0f}°" for a in angles))
for charge in charges:
    depths = [r["depth_m"] for r in rows if r["charge"] == charge]
    print(f"{charge:>10}" + "".join(f"{d:>10.4f}" for d in depths))
assert len(rows) == len(charges) * len(angles)
assert all(0 < r["depth_m"] < 1 for r in rows)
