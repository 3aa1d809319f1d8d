#!/usr/bin/python3
"""The numbers of docs/waves.md from the outputs of `dembond paper --only wave-soft,wave-stiff,
wave-soft-poly,wave-stiff-poly,wave-breakable --out DIR`:

    /usr/bin/python3 scripts/wave_numbers.py DIR [--json FILE]

For each wave run: the arrival time of the front in each region (first time |vy| reaches 10 %
and 1/3 of the boundary speed, linearly interpolated), the wave speed fitted to region-centre
height against arrival time (regions 2-6), the expected (affine) speed from summary.json, the
rise time (10 % to 90 % of the boundary speed) and peak |vy| per region; for wave-breakable the
region-2 peak, the time integral of |vy| and the broken bonds per strength.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np


def read_series(path: Path) -> dict:
    with open(path) as f:
        rows = list(csv.reader(f))
    head, body = rows[0], rows[1:]
    out = {}
    for k, name in enumerate(head):
        try:
            out[name] = np.array([float(r[k]) for r in body])
        except ValueError:
            pass
    return out


def crossing(t, y, level):
    """First time |y| reaches level (linear interpolation), or None."""
    a = np.abs(y)
    idx = np.nonzero(a >= level)[0]
    if not len(idx):
        return None
    k = idx[0]
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (level - a[k - 1]) / (a[k] - a[k - 1]) * (t[k] - t[k - 1]))


def fit_speed(points):
    """Least-squares slope of height against time."""
    if len(points) < 2:
        return None
    t = np.array([p[0] for p in points])
    y = np.array([p[1] for p in points])
    return float(np.polyfit(t, y, 1)[0])


def wave_run(run_dir: Path) -> dict:
    s = json.loads((run_dir / "summary.json").read_text())
    t = read_series(run_dir / "series.csv")
    vb = abs(s["boundary_velocity"][1])
    bands = {int(r["name"].split("_")[-1]): (r["ymin"], r["ymax"]) for r in s["regions"]}
    centre = {k: 0.5 * (max(a, 0.0) + min(b, 52e-3)) for k, (a, b) in bands.items()}
    out = {"expected_speed": s.get("expected_wave_speed"), "boundary_velocity": vb,
           "wave_speed_estimate": s.get("wave_speed_estimate"), "dt": s.get("dt"),
           "wall_seconds": s.get("wall_seconds"), "regions": {}}
    for level_name, level in (("10%", 0.1), ("1/3", 1.0 / 3.0)):
        pts = []
        for k in sorted(bands):
            col = f"vy_region_{k}"
            ta = crossing(t["time"], t[col], level * vb)
            out["regions"].setdefault(k, {})[f"arrival_{level_name}"] = ta
            if ta is not None and k >= 2:
                pts.append((ta, centre[k]))
        out[f"speed_{level_name}"] = fit_speed(pts)
    for k in sorted(bands):
        col = f"vy_region_{k}"
        r = out["regions"][k]
        t90 = crossing(t["time"], t[col], 0.9 * vb)
        r["rise_10_90"] = None if t90 is None or r["arrival_10%"] is None else t90 - r["arrival_10%"]
        r["peak"] = float(np.max(np.abs(t[col])))
        r["centre"] = centre[k]
    # the wave's stress: the mean force the boundary pulls with (its work over its displacement)
    # until the front reaches the top region, per metre of the bottom's width
    t6 = out["regions"][max(bands)].get("arrival_10%")
    if "w_boundary" in t and t6:
        w6 = float(np.interp(t6, t["time"], t["w_boundary"])) - float(t["w_boundary"][0])
        width = s["regions"][0]["xmax"] - s["regions"][0]["xmin"]
        out["boundary_stress"] = w6 / (vb * t6) / width
    for k in ("ke", "e_bond", "e_contact", "w_boundary", "w_damping", "w_friction", "w_fracture"):
        if k in t:
            out.setdefault("energy", {})[k] = float(t[k][-1])
    if "ke" in t:
        total = t["ke"] + t["e_bond"] + t["e_contact"] + t["w_friction"] + t.get("w_fracture", 0 * t["ke"])
        # the prescribed disks jump to the boundary speed at t = 0: kinetic energy given by fiat,
        # not by a force over a displacement, so not in w_boundary (the group's mass; for runs
        # older than group_mass in summary.json, the mean mass of a disk, right for equal disks)
        e = s["wave_speed_estimate"]
        row_mass = e.get("group_mass", e["mass"] * e["group_disks"] / e["disks"])
        jump = 0.5 * row_mass * vb * vb
        work = t["w_boundary"] - t["w_boundary"][0] + jump * (t["time"] > 0)
        out["energy_error"] = float(np.max(np.abs(total - total[0] - work)) / max(np.max(np.abs(work)), 1e-300))
    return out


def deposit(packing: Path, width=40e-3, gap_ratio=0.5, min_delta=0.005) -> dict:
    """The deposit file as the experiments bond it (src/generate/bonding.cpp): every pair whose
    gap is below gap_ratio R (R the pair's harmonic mean radius) is bonded, and a bond whose
    half-gap over R is below min_delta takes that floor."""
    rows = [line for line in Path(packing).read_text().splitlines() if line and not line.startswith("#")]
    x, y, r = np.array([[float(v) for v in line.split(",")] for line in rows[1:]]).T  # after the x,y,r header
    i, j = np.triu_indices(len(r), 1)
    gap = np.hypot(x[j] - x[i], y[j] - y[i]) - r[i] - r[j]
    R = 2 * r[i] * r[j] / (r[i] + r[j])
    bonded = gap < gap_ratio * R
    top = float(np.max(y + r))
    return {"disks": len(r), "r_min": float(r.min()), "r_max": float(r.max()), "r_mean": float(r.mean()),
            "r_std": float(r.std()), "top": top, "solid_fraction": float(np.pi * np.sum(r * r) / (width * top)),
            "bonds": int(bonded.sum()), "bonds_per_disk": 2 * float(bonded.sum()) / len(r),
            "touching": int((bonded & (gap <= 0)).sum()),
            "at_floor": int((bonded & (0.5 * gap / R <= min_delta)).sum()),
            "gap_below_0.1R": int((bonded & (gap < 0.1 * R)).sum()),
            "floor_row": int(np.sum(y - r < 1e-7)), "floor_row_top_centre": float(np.max(y[y - r < 1e-7])),
            "lowest_other_centre": float(np.min(y[y - r >= 1e-7]))}


def breakable(run_dir: Path) -> dict:
    t = read_series(run_dir / "series.csv")
    out = {}
    for s in ("strong", "intermediate", "weak"):
        y = t[f"vy_region_2_{s}"]
        sub = run_dir / s
        breaks = sum(1 for _ in open(sub / "breaks.csv")) - 1 if (sub / "breaks.csv").is_file() else None
        summ = json.loads((sub / "summary.json").read_text())
        out[s] = {"peak": float(np.max(np.abs(y))), "integral": float(np.trapz(np.abs(y), t["time"])),
                  "final": float(y[-1]), "broken": breaks, "bonds": summ.get("bonds_initial"),
                  "T": summ["parameters"]["bonding"]["T"],
                  "arrival_10%": crossing(t["time"], y, 0.1),
                  "mean_late": float(np.mean(y[len(y) // 2:]))}
    return out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--json")
    a = ap.parse_args()
    d = Path(a.dir)
    res = {}
    for name in ("wave-soft", "wave-stiff", "wave-soft-poly", "wave-stiff-poly"):
        if (d / name / "summary.json").is_file():
            res[name] = wave_run(d / name)
    for name in ("strong", "intermediate", "weak"):
        if (d / "wave-breakable" / name / "summary.json").is_file():
            res[f"wave-breakable/{name}"] = wave_run(d / "wave-breakable" / name)
    if (d / "wave-breakable" / "series.csv").is_file():
        res["wave-breakable"] = breakable(d / "wave-breakable")
    for name in ("wave-soft", "wave-soft-poly"):
        if name in res:
            summ = json.loads((d / name / "summary.json").read_text())
            res[f"deposit of {name}"] = deposit(Path(summ["parameters"]["packing"]["file"]))
    for name, r in res.items():
        print(f"== {name}")
        if name.startswith("deposit"):
            print("  " + ", ".join(f"{k} {v:.4g}" for k, v in r.items()))
            continue
        if "regions" in r:
            g = lambda v: "-" if v is None else f"{v:.4g}"
            ratio = None if r["speed_10%"] is None else r["speed_10%"] / r["expected_speed"]
            print(f"  expected (affine) {g(r['expected_speed'])} m/s; fitted 10 %: {g(r['speed_10%'])} m/s, "
                  f"1/3: {g(r['speed_1/3'])} m/s; ratio 10 %/expected {g(ratio)}")
            for k, q in r["regions"].items():
                f = lambda v, s=1e6: "-" if v is None else f"{v * s:.4g}"
                print(f"  region {k} (y = {q['centre'] * 1e3:.1f} mm): arrival 10 % {f(q['arrival_10%'])} us, "
                      f"1/3 {f(q['arrival_1/3'])} us, rise 10-90 % {f(q['rise_10_90'])} us, peak {q['peak']:.3f} m/s")
            if r.get("boundary_stress"):
                print(f"  mean tensile stress at the boundary until the front reaches the top region: "
                      f"{r['boundary_stress'] / 1e6:.4g} MPa")
            if "energy_error" in r:
                print(f"  energy: max |E - E0 - W_boundary - jump| / max |W_boundary + jump| = {r['energy_error']:.2e}")
        else:
            for s, q in r.items():
                print(f"  {s}: T = {q['T']:g}, peak {q['peak']:.3f} m/s, int |vy| dt {q['integral']:.4g} m, "
                      f"final {q['final']:.3f}, mean 2nd half {q['mean_late']:.3f}, broken {q['broken']} of {q['bonds']}")
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
