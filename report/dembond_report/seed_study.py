"""The seed and size study of the shear claims (Figs. 10-13 and the remark on unbonded samples):
its table, seeds.csv, made from the runs of `dembond paper --full` (DIR/study/NAME/seedS-nN)
or of experiments/paper/studies/seed-study (OUT/runs/NAME/seedS-nN).

One row per sample (seed, disks) whose four runs (shear-nc, shear-oc and their unbonded twins)
are all there, with the numbers behind the claims; the quantities are the report's
(shear.shear_numbers: residual = mean tau over the last 30 % of the shear strain, peak =
largest running mean over 1/20 of the shear rows, dev = change of ev during shear, + =
compaction), so that the report and the study cannot disagree. shear.seed_study_claims judges
the table by the 95 % interval of each mean (stats.py), one sample size at a time.

seeds.json beside seeds.csv says where the table comes from (command, version, date); the
report labels the claims with it ("stored" for experiments/paper/results/, "this run" for
`--full`).
"""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

import numpy as np

from . import common as c
from . import shear
from . import stats

EXPERIMENTS = ("shear-nc", "shear-oc", "shear-nc-unbonded", "shear-oc-unbonded")
# the two a sample needs; the unbonded twins do not depend on any bonding choice, so a
# sensitivity study of one (seed-study --bonded-only) leaves them out and its unbonded columns empty
BONDED = EXPERIMENTS[:2]
_SAMPLE = re.compile(r"^seed(\d+)-n(\d+)$")


def samples(runs_dir, names=EXPERIMENTS) -> list[tuple[int, int]]:
    """The (seed, disks) of which every experiment in `names` has a run folder under runs_dir, in order."""
    found = None
    for name in names:
        folder = Path(runs_dir) / name
        here = {(int(m[1]), int(m[2])) for p in folder.iterdir() if (m := _SAMPLE.match(p.name))} \
            if folder.is_dir() else set()
        found = here if found is None else found & here
    return sorted(found or (), key=lambda s: (s[1], s[0]))


def sample_numbers(folder) -> dict | None:
    """The shear numbers of one run and the state before shear (None if it did not finish)."""
    folder = Path(folder)
    summary = folder / "summary.json"
    if not summary.is_file() or json.loads(summary.read_text()).get("status") != "ok":
        return None
    t = c.read_csv(folder / "series.csv", shear.COLUMNS + ("bonds_intact",))
    res = shear.shear_numbers(t)
    if res["residual"] is None:
        return None
    first = int(np.nonzero(c.rows_where(t, "stage", "shear"))[0][0])
    before = max(first - 1, 0)
    res["ev_before"] = float(t["ev"][before])
    res["bonds_before"] = float(t["bonds_intact"][before]) if first > 0 else float("nan")
    clusters = folder / "clusters_before_shear.csv"
    table = c.read_csv(clusters, ("size", "gyration_radius")) if clusters.is_file() else None
    res["compactness"] = shear.compactness(table)
    return res


def _ratio(a, b):
    ok = a is not None and b is not None and b != 0 and math.isfinite(a) and math.isfinite(b)
    return a / b if ok else float("nan")


def _value(a):
    return float("nan") if a is None else a


def rows(runs_dir, only=None, names=EXPERIMENTS) -> list[dict]:
    """One row per sample whose runs of `names` (EXPERIMENTS, or BONDED for a study of a bonding
    choice) all finished (of those in `only`, a list of (seed, disks), if given): the columns of
    seeds.csv, those of an experiment not in `names` empty."""
    out = []
    for seed, disks in samples(runs_dir, names):
        if only is not None and (seed, disks) not in only:
            continue
        n = {name: sample_numbers(Path(runs_dir) / name / f"seed{seed}-n{disks}") for name in EXPERIMENTS}
        if any(n[e] is None for e in names):
            continue
        none = {k: None for k in ("peak", "residual", "dev")}
        nc, oc, unc, uoc = (n[e] or none for e in EXPERIMENTS)
        out.append({
            "seed": seed, "disks": disks,
            "peak_over_residual": _ratio(oc["peak"], nc["residual"]),
            "nc_residual": nc["residual"], "oc_peak": oc["peak"], "oc_residual": oc["residual"],
            "oc_gamma_peak": oc["gamma_peak"], "gamma_max": min(v["gamma_max"] for v in n.values() if v is not None),
            "oc_residual_over_nc": _ratio(oc["residual"], nc["residual"]),
            "oc_peak_over_own_residual": _ratio(oc["peak"], oc["residual"]),
            "nc_peak_over_own_residual": _ratio(nc["peak"], nc["residual"]),
            "nc_dev": nc["dev"], "oc_dev": oc["dev"],
            "nc_contracts": int(nc["dev"] > 0), "oc_dilates": int(oc["dev"] < 0),
            "nc_ev_before": nc["ev_before"], "oc_ev_before": oc["ev_before"],
            "nc_bonds_before": nc["bonds_before"], "oc_bonds_before": oc["bonds_before"],
            "compactness_oc_over_nc": _ratio(oc["compactness"], nc["compactness"]),
            "unbonded_nc_residual": _value(unc["residual"]), "unbonded_oc_peak": _value(uoc["peak"]),
            "unbonded_peak_over_residual": _ratio(uoc["peak"], unc["residual"]),
            "unbonded_nc_peak_over_own_residual": _ratio(unc["peak"], unc["residual"]),
            "unbonded_oc_residual_over_nc": _ratio(uoc["residual"], unc["residual"]),
            "unbonded_nc_dev": _value(unc["dev"]), "unbonded_oc_dev": _value(uoc["dev"]),
            "servo_worst": max(v["servo"] for v in n.values() if v is not None),
        })
    return out


# quantity of seeds.csv, what the paper says (for summary.md)
SUMMARY = (("peak_over_residual", "1.25"), ("oc_residual_over_nc", "1"),
           ("oc_peak_over_own_residual", "> 1 (softening)"), ("nc_peak_over_own_residual", "about 1 (no peak)"),
           ("nc_dev", "> 0 (volume decreases)"), ("oc_dev", "< 0 (dilates)"),
           ("compactness_oc_over_nc", "< 1 (more compact clusters)"),
           ("unbonded_peak_over_residual", "1 (no effect of OC)"),
           ("unbonded_nc_peak_over_own_residual", "(noise level of the peak measure)"),
           ("unbonded_oc_residual_over_nc", "1"), ("oc_gamma_peak", "(where the OC peak lies)"),
           ("servo_worst", "small"))


def _stat(values) -> str:
    v = np.array([x for x in values if x is not None and math.isfinite(x)])
    if not len(v):
        return "-"
    if len(v) == 1:
        return f"{v[0]:.3g}"
    n, mean, lo, hi = stats.mean_interval(v)
    return f"{mean:.3g} (95 % interval {lo:.3g} to {hi:.3g}; range {v.min():.3g} to {v.max():.3g}, n = {n})"


def summary_text(table: list[dict], provenance: dict) -> str:
    lines = ["# Seed and size study of the shear experiments", "",
             f"Made by `{provenance.get('command', '?')}` ({provenance.get('version', '?')}, "
             f"{provenance.get('started', '?')}). Definitions: report/dembond_report/seed_study.py; "
             "intervals: Student's t, 95 %, over the seeds (report/dembond_report/stats.py).", ""]
    for disks in sorted({r["disks"] for r in table}):
        rs = [r for r in table if r["disks"] == disks]
        lines += [f"## {disks} disks ({len(rs)} seed{'s' if len(rs) > 1 else ''}: "
                  f"{', '.join(str(r['seed']) for r in rs)}; sheared to gamma = {min(r['gamma_max'] for r in rs):.3g})",
                  "", "| quantity | paper | mean (interval, range) |", "|---|---|---|"]
        lines += [f"| {key} | {paper} | {_stat([r[key] for r in rs])} |" for key, paper in SUMMARY]
        lines.append(f"| NC contracts / OC dilates | all | {sum(r['nc_contracts'] for r in rs)} / "
                     f"{sum(r['oc_dilates'] for r in rs)} of {len(rs)} |")
        lines.append("")
    return "\n".join(lines)


def take_unbonded(table: list[dict], stored_csv) -> None:
    """Fills the unbonded columns of a study of a bonding choice (run with names = BONDED) from
    a stored seeds.csv where they are empty, row by row for the same (seed, disks): the unbonded experiments do not
    depend on any bonding key, so their numbers are those of the stored runs, and the paired
    bonded-minus-unbonded claim can be made. A row the stored table lacks keeps them empty."""
    with open(stored_csv, newline="") as f:
        stored = {(int(r["seed"]), int(r["disks"])): r for r in csv.DictReader(f)}
    for row in table:
        other = stored.get((row["seed"], row["disks"]))
        for column in row:
            empty = isinstance(row[column], float) and math.isnan(row[column])
            if column.startswith("unbonded_") and empty and other is not None and other.get(column, "") != "":
                row[column] = float(other[column])


def write(runs_dir, out_dir, provenance: dict, only=None, names=EXPERIMENTS, unbonded_from=None) -> list[dict]:
    """seeds.csv, seeds.json (the provenance) and summary.md of the runs under runs_dir (of
    the samples in `only`, if given), in out_dir; returns the rows (none: nothing is written).
    unbonded_from: a stored seeds.csv whose unbonded columns fill those of this table
    (take_unbonded)."""
    table = rows(runs_dir, only, names)
    if not table:
        return table
    if unbonded_from is not None:
        take_unbonded(table, unbonded_from)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with open(out_dir / "seeds.csv", "w", newline="") as f:
        w = csv.DictWriter(f, list(table[0].keys()), lineterminator="\n")
        w.writeheader()
        for r in table:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    (out_dir / "seeds.json").write_text(json.dumps(provenance, indent=1) + "\n")
    (out_dir / "summary.md").write_text(summary_text(table, provenance))
    return table
