#!/usr/bin/python3
"""Make experiments/paper/data/wave-deposit.csv, the deposit of the stress-wave experiments
(wave-soft, wave-stiff, wave-breakable; paper §4, Fig. 14), by a real gravity deposition;
with --poly, wave-deposit-poly.csv, the polydisperse deposit of wave-soft-poly and
wave-stiff-poly (radii uniform in 0.8-1.2 mm, scenario wave-deposit-poly.toml).

    /usr/bin/python3 experiments/paper/data/make_wave_deposit.py [--poly] [--dembond BUILD/dembond]

It runs `dembond run wave-deposit.toml` (the deposition generator: rows of disks dropped
into a box and settled under gravity, one row after the other), reads the first snapshot of
that run (the disks as the generator left them, before any step of the scenario's own stage)
and writes the centres and radii as CSV (x, y, r in m), with '#' lines that say how the file
was made; dembond copies those lines into summary.json (parameters.packing.notes). It prints
the numbers the scenarios use: the deposit's height and the disks resting on the floor.
About 3 minutes on one core; a little more with --poly (rows of 15 disks instead of 18: more rows).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]


def read_disks(vtp: Path):
    """(x, y, r) lists from a dembond snapshot (VTK XML PolyData, ASCII)."""
    root = ET.parse(vtp).getroot()
    piece = root.find("PolyData/Piece")
    points = [float(v) for v in piece.find("Points/DataArray").text.split()]
    radius = None
    for arr in piece.find("PointData"):
        if arr.get("Name") == "radius":
            radius = [float(v) for v in arr.text.split()]
    x, y = points[0::3], points[1::3]
    return x, y, radius


def packing_radius(scenario: Path):
    """[packing] radius of a scenario file (a number, or {min, max}), following `extends`."""
    with open(scenario, "rb") as f:
        table = tomllib.load(f)
    radius = table.get("packing", {}).get("radius")
    if radius is None and "extends" in table:
        return packing_radius(scenario.parent / table["extends"])
    return radius


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dembond", default=str(ROOT / "build/release/dembond"), help="the dembond binary")
    ap.add_argument("--poly", action="store_true",
                    help="the polydisperse deposit: wave-deposit-poly.toml into wave-deposit-poly.csv")
    ap.add_argument("--out", help="the CSV to write (default wave-deposit.csv, or wave-deposit-poly.csv with --poly)")
    ap.add_argument("--from-run", help="use the outputs of an earlier `dembond run` of the scenario in this folder")
    args = ap.parse_args()
    stem = "wave-deposit-poly" if args.poly else "wave-deposit"
    scenario = HERE / f"{stem}.toml"
    args.out = args.out or str(HERE / f"{stem}.csv")
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(args.from_run) if args.from_run else Path(tmp) / "run"
        if not args.from_run:
            subprocess.run([args.dembond, "run", str(scenario), "--out", str(run_dir)], check=True)
        summary = json.loads((run_dir / "summary.json").read_text())
        frames = sorted((run_dir / "snapshots").glob("frame_*.vtp"))  # the disks (bonds_, contacts_: their own files)
        x, y, r = read_disks(frames[0])
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip() or "unknown"
    p = summary["parameters"]["packing"]
    radius = packing_radius(scenario)
    if isinstance(radius, dict):  # a range: the generator sizes its rows by the largest radius
        sizes = (f"disks (r uniform in {radius['min']:g}-{radius['max']:g} m, drawn {min(r):.4g}-{max(r):.4g} m)")
        rmax = radius["max"]
    else:
        sizes, rmax = f"equal disks (r = {r[0]:g} m)", r[0]
    flag = " --poly" if args.poly else ""
    notes = [
        f"{len(x)} {sizes} dropped in rows of {int(p['width'] / (2.2 * rmax))} "
        f"into a box {p['width']:g} m wide (floor and two walls) and settled under g = {p['gravity']:g} m/s^2",
        f"made by experiments/paper/data/make_wave_deposit.py{flag}: `dembond run {scenario.name}` (the deposition",
        f"generator, src/generate/deposition.cpp), seed {summary['parameters']['seed']}, "
        f"{summary['wall_seconds']:.0f} s, dembond at commit {commit}",
    ]
    with open(args.out, "w") as f:
        for line in notes:
            f.write(f"# {line}\n")
        f.write("x,y,r\n")
        for xi, yi, ri in zip(x, y, r):
            f.write(f"{xi:.12g},{yi:.12g},{ri:.12g}\n")
    top = max(yi + ri for yi, ri in zip(y, r))
    print(f"wrote {args.out}: {len(x)} disks, top of the deposit {top:.6g} m, highest centre {max(y):.6g} m")
    # the loaded boundary row (group "bottom"): the disks resting on the floor (their bottom at
    # y = 0 but for the overlap gravity makes, at most ~1e-8 m), and the lowest centre of any
    # other disk; a threshold between the two selects exactly that row
    floor = [k for k in range(len(x)) if y[k] - r[k] < 1e-7]
    above = min(y[k] for k in range(len(x)) if k not in floor)
    print(f"{len(floor)} disks rest on the floor, highest centre {max(y[k] for k in floor):.6g} m; "
          f"lowest centre of the others {above:.6g} m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
