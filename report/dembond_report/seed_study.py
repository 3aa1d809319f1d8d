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
        none = {k: None for k in ("peak", "residual", "dev", "level")}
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
            # "levels out": the change of tau over the last 30 % of gamma / the residual
            "nc_level": _value(nc["level"]), "unbonded_nc_level": _value(unc["level"]),
        })
    return out


# The columns of seeds.csv that one normally consolidated run makes alone (the prefix of its
# columns): they can be added to a stored table from new runs of that experiment only (add_runs)
OWN_COLUMNS = {"shear-nc": "", "shear-nc-unbonded": "unbonded_"}


def own_columns(name: str, n: dict) -> dict:
    """The columns of seeds.csv that the run of `name` (an OWN_COLUMNS experiment) makes alone,
    from its sample_numbers n."""
    pre = OWN_COLUMNS[name]
    return {f"{pre}nc_residual": _value(n["residual"]),
            f"{pre}nc_peak_over_own_residual": _ratio(n["peak"], n["residual"]),
            f"{pre}nc_dev": _value(n["dev"]), f"{pre}nc_level": _value(n["level"])}


# quantity of seeds.csv, what the paper says (for summary.md)
SUMMARY = (("peak_over_residual", "1.25"), ("oc_residual_over_nc", "1"),
           ("oc_peak_over_own_residual", "> 1 (softening)"), ("nc_peak_over_own_residual", "about 1 (no peak)"),
           ("nc_dev", "> 0 (volume decreases)"), ("oc_dev", "< 0 (dilates)"),
           ("compactness_oc_over_nc", "< 1 (more compact clusters)"),
           ("unbonded_peak_over_residual", "1 (no effect of OC)"),
           ("unbonded_nc_peak_over_own_residual", "(noise level of the peak measure)"),
           ("unbonded_oc_residual_over_nc", "1"), ("oc_gamma_peak", "(where the OC peak lies)"),
           ("nc_level", "< 0.1 (levels out)"), ("unbonded_nc_level", "< 0.1 (levels out)"),
           ("servo_worst", "small"))


def _stat(values) -> str:
    v = np.array([x for x in values if x is not None and math.isfinite(x)])
    if not len(v):
        return "-"
    if len(v) == 1:
        return f"{v[0]:.3g}"
    n, mean, lo, hi = stats.mean_interval(v)
    return f"{mean:.3g} (95 % interval {lo:.3g} to {hi:.3g}; range {v.min():.3g} to {v.max():.3g}, n = {n})"


def _gamma(rs) -> str:
    g = [v for r in rs if (v := r.get("gamma_max")) is not None and math.isfinite(v)]
    return f"{min(g):.3g}" if g else "?"


def summary_text(table: list[dict], provenance: dict) -> str:
    lines = ["# Seed and size study of the shear experiments", "",
             f"Made by `{provenance.get('command', '?')}` ({provenance.get('version', '?')}, "
             f"{provenance.get('started', '?')}). Definitions: report/dembond_report/seed_study.py; "
             "intervals: Student's t, 95 %, over the seeds (report/dembond_report/stats.py).", ""]
    for disks in sorted({r["disks"] for r in table}):
        rs = [r for r in table if r["disks"] == disks]
        lines += [f"## {disks} disks ({len(rs)} seed{'s' if len(rs) > 1 else ''}: "
                  f"{', '.join(str(r['seed']) for r in rs)}; sheared to gamma = {_gamma(rs)})",
                  "", "| quantity | paper | mean (interval, range) |", "|---|---|---|"]
        lines += [f"| {key} | {paper} | {_stat([r.get(key) for r in rs])} |" for key, paper in SUMMARY]
        count = lambda key: sum(int(v) for r in rs if (v := r.get(key)) is not None and math.isfinite(v))  # noqa: E731
        lines.append(f"| NC contracts / OC dilates | all | {count('nc_contracts')} / "
                     f"{count('oc_dilates')} of {len(rs)} |")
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


def _cell(v) -> str:
    return "" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.6g}" if isinstance(v, float) else str(v)


def add_runs(stored_csv, runs_dir, out_dir, provenance: dict, names) -> dict:
    """A stored seeds.csv with the columns that the runs of `names` (OWN_COLUMNS experiments,
    under runs_dir/NAME/seedS-nN) make alone filled in, row by row for the same (seed, disks),
    written with seeds.json and summary.md into out_dir. Columns the stored table lacks are
    added (empty where a row has no finished run); columns it has are not changed, but
    compared with the new runs' numbers (to the table's 6 significant digits): equal in every
    row, the new runs are the stored ones made again. seeds.json is the stored provenance
    (stored_csv's seeds.json) with an entry in "added": the columns, `provenance` (command,
    version, date) and that comparison. Returns that entry."""
    stored_csv = Path(stored_csv)
    with open(stored_csv, newline="") as f:
        reader = csv.DictReader(f)
        fields, table = list(reader.fieldnames), list(reader)
    added, same, differ, rows_filled = [], 0, [], 0
    for name in names:
        if name not in OWN_COLUMNS:
            raise ValueError(f"{name}: only {', '.join(OWN_COLUMNS)} make columns of their own")
        for row in table:
            n = sample_numbers(Path(runs_dir) / name / f"seed{row['seed']}-n{row['disks']}")
            cols = own_columns(name, n or dict.fromkeys(("residual", "peak", "dev", "level")))
            rows_filled += n is not None
            for col, v in cols.items():
                if col not in fields:
                    fields.append(col)
                    added.append(col)
                if col in added:
                    row[col] = _cell(v)
                elif n is not None and row.get(col, "") != "":
                    if row[col] == _cell(v):
                        same += 1
                    else:
                        differ.append(f"seed {row['seed']} n {row['disks']} {col}: stored {row[col]}, new {_cell(v)}")
        for row in table:
            for col in added:
                row.setdefault(col, "")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with open(out_dir / "seeds.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fields, lineterminator="\n")
        w.writeheader()
        w.writerows(table)
    meta_path = stored_csv.parent / "seeds.json"
    meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {}
    entry = dict(provenance, experiments=list(names), columns=added, rows=rows_filled,
                 check=(f"all {same} cells of the stored columns that these runs also make are equal to theirs: "
                        "the stored runs made again" if not differ else
                        f"{len(differ)} of {len(differ) + same} cells of the stored columns that these runs also make "
                        "differ from theirs (these are other runs of the same seeds and scenario): " + "; ".join(differ)))
    meta.setdefault("added", []).append(entry)
    (out_dir / "seeds.json").write_text(json.dumps(meta, indent=1, ensure_ascii=False) + "\n")
    floats = [{k: (float(v) if v not in ("", None) else math.nan) for k, v in r.items()} for r in table]
    for r in floats:
        r["seed"], r["disks"] = int(r["seed"]), int(r["disks"])
    note = [f"Columns {', '.join(added) or '(none)'} added from new runs of {', '.join(names)} by "
            f"`{entry.get('command', '?')}` ({entry.get('version', '?')}, {entry.get('started', '?')}); "
            f"{entry['check']}.", ""]
    text = summary_text(floats, meta).split("\n")
    (out_dir / "summary.md").write_text("\n".join(text[:4] + note + text[4:]))
    return entry
