#!/usr/bin/python3
"""report/make_lab_report.py on synthetic test folders: the page lists each test's properties
(converted to MPa, GPa, % as its headers say), draws its figures, and shows a broken test's
error without losing the others (exit 1). Run by ctest (report.lab)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "report" / "make_lab_report.py"


def write_run(folder: Path, columns: dict, props: dict, stage: str = "load") -> None:
    folder.mkdir(parents=True)
    names = list(columns)
    rows = len(columns[names[0]])
    lines = ["step,time,stage," + ",".join(names)]
    lines.append("0,0,settle," + ",".join("0" for _ in names))
    for k in range(rows):
        lines.append(f"{100 * (k + 1)},{1e-6 * (k + 1)},{stage}," + ",".join(repr(columns[n][k]) for n in names))
    (folder / "series.csv").write_text("\n".join(lines) + "\n")
    (folder / "properties.json").write_text(json.dumps(props))
    disks = ["# note", "x,y,r"] + [f"{0.002 * i},{0.002 * j},0.001" for i in range(10) for j in range(20)]
    (folder / "final_packing.csv").write_text("\n".join(disks) + "\n")
    (folder / "breaks.csv").write_text("step,time,i,j,x,y,mode\n50,0,1,2,0.01,0.01,tension\n300,0,3,4,0.01,0.02,tension\n")


def compression(peak: float, lateral: float) -> dict:
    ea = [1e-4 * k for k in range(40)]
    q = [min(e / 0.002, 1.0) * peak if e <= 0.002 else peak * 0.8 for e in ea]
    return {"axial_strain": ea, "lateral_strain": [-0.2 * e for e in ea], "axial_stress": [x + lateral for x in q],
            "lateral_stress": [lateral] * len(ea), "deviator": q}


def main() -> int:
    failures = []
    checks = [0]

    def check(cond: bool, what: str) -> None:
        checks[0] += 1
        if not cond:
            failures.append(what)

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "lab"
        tests = []
        for label, s3, peak in [("s3-1MPa", 1e6, 3e6), ("s3-2MPa", 2e6, 4e6)]:
            props = {"test": "biaxial", "loading_stage": "load", "confining_stress": s3, "peak_deviator": peak,
                     "residual_deviator": 0.8 * peak, "axial_strain_at_peak": 0.002, "E50": 1.5e9, "nu": 0.2,
                     "dilatancy_angle_deg": 5.0, "confining_stress_error": 0.02, "label": label}
            write_run(out / "biaxial" / label, compression(peak, s3), props)
            tests.append(props)
        (out / "biaxial" / "properties.json").write_text(json.dumps(
            {"test": "biaxial", "tests": tests, "cohesion": 1.2e6, "friction_angle_deg": 11.5, "fit_residual": 0.0}))
        write_run(out / "ucs", compression(7.5e5, 0.0),
                  {"test": "ucs", "loading_stage": "load", "ucs": 7.5e5, "E50": 6.0e8, "nu": 0.12,
                   "axial_strain_at_peak": 0.002, "residual_stress": 5e5,
                   "specimen_at_loading": {"disks": 200, "bonds_per_disk": 4.8, "solid_fraction": 0.8}})
        (out / "brazilian").mkdir()  # a test that failed before writing anything
        r = subprocess.run([sys.executable, str(SCRIPT), str(out)], capture_output=True, text=True)
        check(r.returncode == 1, f"a broken test makes the exit status 1, got {r.returncode}: {r.stderr}")
        page = (out / "index.html").read_text()
        check("Biaxial compression" in page and "Unconfined compression" in page, "both tests have sections")
        check("<td>0.75</td>" in page, "the UCS in MPa (0.75)")
        check("<td>0.6</td>" in page, "E50 in GPa (0.6)")
        check("<td>11.5</td>" in page and "<td>1.2</td>" in page, "the friction angle and the cohesion in MPa")
        check("could not be drawn" in page, "the broken Brazilian folder shows its error")
        for name in ["biaxial-curves.png", "biaxial-failure.png", "ucs.png"]:
            png = out / "figures" / name
            check(png.exists() and png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 10000,
                  f"{name} is a drawn PNG")
            check(f"figures/{name}" in page, f"the page shows {name}")
        r = subprocess.run([sys.executable, str(SCRIPT), str(Path(tmp) / "missing")], capture_output=True, text=True)
        check(r.returncode == 2, "a missing folder is a usage error (2)")
    for f in failures:
        print("FAIL:", f)
    print(f"{checks[0] - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
