#!/usr/bin/python3
"""Build the report of `dembond lab`: per test its curves, the failure pattern of the specimen
(final disks, bonds broken while loading in red) and the table of properties.json, and
DIR/index.html, one page.

    /usr/bin/python3 report/make_lab_report.py DIR [--source-dir REPO_ROOT]

DIR holds one folder per test (biaxial, ucs, brazilian), as `dembond lab` writes them; a
biaxial folder is a sweep with one sub-folder per confining stress. Exit status 0 when the
page was written and every test folder could be read, 1 when a test could not be drawn (the
page is written anyway and shows the error), 2 on bad arguments.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import html
import json
import math
import sys
import traceback
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

plt.rcParams.update({"figure.dpi": 100, "savefig.dpi": 110, "font.size": 9, "axes.grid": True, "grid.alpha": 0.3})

MPA = 1e-6

# ---------------------------------------------------------------------------------------
# reading a run folder
# ---------------------------------------------------------------------------------------


def read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def column(rows: list[dict], name: str) -> list[float]:
    return [float(r[name]) if r[name] not in ("", "nan") else math.nan for r in rows]


def read_json(path: Path) -> dict:
    with open(path) as f:
        return json.load(f)


def loading_rows(run: Path, stage: str) -> list[dict]:
    return [r for r in read_csv(run / "series.csv") if r["stage"] == stage]


# ---------------------------------------------------------------------------------------
# figures
# ---------------------------------------------------------------------------------------


def failure_pattern(ax, run: Path, stage: str, title: str) -> None:
    """The final disks, and the bonds broken during the loading stage as red dots."""
    disks = read_csv(run / "final_packing.csv")
    ax.add_collection(PatchCollection([Circle((float(d["x"]), float(d["y"])), float(d["r"])) for d in disks],
                                      facecolor="0.82", edgecolor="0.55", linewidth=0.2))
    first = loading_rows(run, stage)
    start = int(first[0]["step"]) if first else 0
    breaks = [b for b in read_csv(run / "breaks.csv") if int(b["step"]) >= start] if (run / "breaks.csv").exists() else []
    ax.scatter([float(b["x"]) for b in breaks], [float(b["y"]) for b in breaks], s=5, c="#c0392b", zorder=3,
               label=f"{len(breaks)} bonds broken while loading")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    ax.legend(loc="lower left", fontsize=7)
    ax.grid(False)


def save(fig, out: Path, name: str) -> str:
    (out / "figures").mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out / "figures" / name, metadata={"Software": None})
    plt.close(fig)
    return f"figures/{name}"


def biaxial(test: Path, out: Path) -> dict:
    props = read_json(test / "properties.json")
    cases = props.get("tests", [])
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    for case in cases:
        run = test / case["label"]
        rows = loading_rows(run, case.get("loading_stage", "load"))
        ea = column(rows, "axial_strain")
        label = f"σ3 = {case.get('confining_stress', math.nan) * MPA:g} MPa"
        ax[0].plot([e * 100 for e in ea], [q * MPA for q in column(rows, "deviator")], label=label)
        ev = [a + lat for a, lat in zip(ea, column(rows, "lateral_strain"))]
        ax[1].plot([e * 100 for e in ea], [v * 100 for v in ev], label=label)
    ax[0].set_xlabel("axial strain (%)")
    ax[0].set_ylabel("deviator σ1 − σ3 (MPa)")
    ax[0].set_title("Stress–strain")
    ax[0].legend(fontsize=7)
    ax[1].set_xlabel("axial strain (%)")
    ax[1].set_ylabel("volumetric strain (%, compaction positive)")
    ax[1].set_title("Volume change")
    s3 = [c["confining_stress"] * MPA for c in cases if "peak_deviator" in c]
    s1 = [(c["confining_stress"] + c["peak_deviator"]) * MPA for c in cases if "peak_deviator" in c]
    ax[2].plot(s3, s1, "o", label="peaks")
    if "friction_angle_deg" in props and s3:
        phi = math.radians(props["friction_angle_deg"])
        b = (1 + math.sin(phi)) / (1 - math.sin(phi))
        a = 2 * props["cohesion"] * math.cos(phi) / (1 - math.sin(phi)) * MPA
        xs = [0.0, max(s3) * 1.1]
        ax[2].plot(xs, [a + b * x for x in xs], "-",
                   label=f"c = {props['cohesion'] * MPA:.3g} MPa, φ = {props['friction_angle_deg']:.1f}°")
    ax[2].set_xlabel("σ3 (MPa)")
    ax[2].set_ylabel("σ1 at peak (MPa)")
    ax[2].set_title("Mohr–Coulomb envelope")
    ax[2].legend(fontsize=7)
    figures = [save(fig, out, "biaxial-curves.png")]
    if cases:
        last = cases[-1]
        fig, axp = plt.subplots(figsize=(5, 5))
        failure_pattern(axp, test / last["label"], last.get("loading_stage", "load"),
                        f"after loading, σ3 = {last['confining_stress'] * MPA:g} MPa")
        figures.append(save(fig, out, "biaxial-failure.png"))
    rows = []
    for c in cases:
        rows.append({"test": c["label"], "σ3 (MPa)": c.get("confining_stress", math.nan) * MPA,
                     "peak deviator (MPa)": c.get("peak_deviator", math.nan) * MPA,
                     "residual deviator (MPa)": c.get("residual_deviator", math.nan) * MPA,
                     "axial strain at peak (%)": c.get("axial_strain_at_peak", math.nan) * 100,
                     "E50 (GPa)": c.get("E50", math.nan) * 1e-9, "ν": c.get("nu", math.nan),
                     "dilatancy (°)": c.get("dilatancy_angle_deg", math.nan),
                     "σ3 error (%)": c.get("confining_stress_error", math.nan) * 100})
    summary = {}
    if "cohesion" in props:
        summary = {"cohesion (MPa)": props["cohesion"] * MPA, "friction angle (°)": props["friction_angle_deg"],
                   "fit residual (MPa)": props["fit_residual"] * MPA}
    elif "fit_error" in props:
        summary = {"Mohr–Coulomb fit": props["fit_error"]}
    return {"title": "Biaxial compression", "figures": figures, "rows": rows, "summary": summary}


def ucs(test: Path, out: Path) -> dict:
    p = read_json(test / "properties.json")
    rows = loading_rows(test, p.get("loading_stage", "load"))
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.5), gridspec_kw={"width_ratios": [1.4, 1]})
    ea = [e * 100 for e in column(rows, "axial_strain")]
    ax[0].plot(ea, [s * MPA for s in column(rows, "axial_stress")], label="axial stress")
    ax[0].set_xlabel("axial strain (%)")
    ax[0].set_ylabel("axial stress (MPa)")
    ax[0].set_title("Unconfined compression")
    twin = ax[0].twinx()
    twin.plot(ea, [e * 100 for e in column(rows, "lateral_strain")], "C1--", label="lateral strain")
    twin.set_ylabel("lateral strain (%, compression positive)")
    twin.grid(False)
    failure_pattern(ax[1], test, p.get("loading_stage", "load"), "failure pattern")
    figures = [save(fig, out, "ucs.png")]
    row = {"test": "ucs", "UCS (MPa)": p.get("ucs", math.nan) * MPA,
           "residual (MPa)": p.get("residual_stress", math.nan) * MPA,
           "axial strain at peak (%)": p.get("axial_strain_at_peak", math.nan) * 100,
           "E50 (GPa)": p.get("E50", math.nan) * 1e-9, "ν": p.get("nu", math.nan)}
    return {"title": "Unconfined compression", "figures": figures, "rows": [row], "summary": specimen(p)}


def brazilian(test: Path, out: Path) -> dict:
    p = read_json(test / "properties.json")
    rows = loading_rows(test, p.get("loading_stage", "load"))
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.5), gridspec_kw={"width_ratios": [1.4, 1]})
    ax[0].plot([d * 1e3 for d in column(rows, "platen_displacement")], [f * 1e-3 for f in column(rows, "platen_force")])
    ax[0].set_xlabel("platen displacement (mm)")
    ax[0].set_ylabel("platen force (kN/m)")
    ax[0].set_title("Brazilian test")
    failure_pattern(ax[1], test, p.get("loading_stage", "load"), "failure pattern")
    figures = [save(fig, out, "brazilian.png")]
    row = {"test": "brazilian", "tensile strength (MPa)": p.get("tensile_strength", math.nan) * MPA,
           "peak force (kN/m)": p.get("peak_force", math.nan) * 1e-3, "diameter (mm)": p.get("diameter", math.nan) * 1e3}
    return {"title": "Brazilian test", "figures": figures, "rows": [row], "summary": specimen(p)}


def specimen(p: dict) -> dict:
    s = p.get("specimen_at_loading", {})
    return {"disks": s.get("disks"), "bonds per disk": s.get("bonds_per_disk"), "solid fraction": s.get("solid_fraction")}


# ---------------------------------------------------------------------------------------
# the page
# ---------------------------------------------------------------------------------------


def cell(v) -> str:
    if isinstance(v, float):
        return "–" if math.isnan(v) else f"{v:.4g}"
    return html.escape(str(v))


def table(rows: list[dict]) -> str:
    if not rows:
        return ""
    head = "".join(f"<th>{html.escape(k)}</th>" for k in rows[0])
    body = "".join("<tr>" + "".join(f"<td>{cell(v)}</td>" for v in r.values()) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


TESTS = {"biaxial": biaxial, "ucs": ucs, "brazilian": brazilian}


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", type=Path)
    parser.add_argument("--source-dir", type=Path, default=Path(__file__).resolve().parent.parent)
    args = parser.parse_args(argv)
    if not args.dir.is_dir():
        print(f"make_lab_report: {args.dir} is not a folder", file=sys.stderr)
        return 2
    sections, failed = [], 0
    for name, build in TESTS.items():
        test = args.dir / name
        if not test.is_dir():
            continue
        try:
            sections.append(build(test, args.dir))
        except Exception as e:  # the page still shows the other tests, and this one's error
            failed += 1
            sections.append({"title": name, "error": f"{type(e).__name__}: {e}", "trace": traceback.format_exc()})
    parts = [f"<h1>dembond lab</h1><p>{datetime.date.today().isoformat()} · stresses and strains compression positive "
             "(rock mechanics); E50 is the secant modulus to half the peak; definitions in docs/lab.md.</p>"]
    for s in sections:
        parts.append(f"<h2>{html.escape(s['title'])}</h2>")
        if "error" in s:
            parts.append(f"<p class='error'>could not be drawn: {html.escape(s['error'])}</p><pre>{html.escape(s['trace'])}</pre>")
            continue
        parts.append(table(s["rows"]))
        if s["summary"]:
            parts.append(table([s["summary"]]))
        parts.extend(f"<img src='{f}' alt='{html.escape(s['title'])}'>" for f in s["figures"])
    page = ("<!doctype html><html><head><meta charset='utf-8'><title>dembond lab</title><style>"
            "body{font-family:sans-serif;max-width:1400px;margin:2em auto;padding:0 1em}"
            "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}"
            "th{background:#f3f3f3}img{max-width:100%;display:block;margin:0.5em 0}.error{color:#b00}"
            "</style></head><body>" + "\n".join(parts) + "</body></html>\n")
    (args.dir / "index.html").write_text(page, encoding="utf-8")
    print(f"make_lab_report: {args.dir / 'index.html'} ({len(sections)} tests, {failed} failed)")
    return 1 if failed or not sections else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
