"""Depth and cap margin against the firing angle, one curve per charge, as a PNG.

Writes depth_margin.png into the working folder.
Run: PYTHONPATH=build/python /usr/bin/python3 docs/examples/depth_margin_plot.py
"""
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import soilpen  # noqa: E402

data = pathlib.Path(__file__).resolve().parents[2] / "data"
soil = soilpen.Soil.from_file(str(data / "soils" / "dry_loose_sand.toml"))
imitator = soilpen.Imitator.from_file(str(data / "imitators" / "trainer.toml"))
angles = [40.0, 45.0, 50.0, 55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0]
rows = soilpen.table(str(data / "charges.toml"), angles, [soil], imitator)

fig, (depth_ax, margin_ax) = plt.subplots(1, 2, figsize=(10, 4))
for charge in dict.fromkeys(r["charge"] for r in rows):
    mine = [r for r in rows if r["charge"] == charge]
    label = f"{charge} ({mine[0]['muzzle_velocity_mps']:.0f} m/s)"
    depth_ax.plot(angles, [r["depth_m"] for r in mine], marker="o", label=label)
    margin_ax.plot(angles, [r["margin_J"] for r in mine], marker="o", label=label)
depth_ax.set(xlabel="firing angle (deg)", ylabel="depth (m)", title="vertical depth")
margin_ax.axhline(0.0, color="grey", linewidth=0.8)
margin_ax.set(xlabel="firing angle (deg)", ylabel="margin (J)", title="cap energy - threshold")
depth_ax.legend()
fig.suptitle(f"{imitator.name} into {soil.name}")
fig.tight_layout()
out = pathlib.Path("depth_margin.png")
fig.savefig(out, dpi=100)
print(f"wrote {out.resolve()} ({len(rows)} rows)")
assert out.stat().st_size > 10000
