"""The seed study of the compaction claims (Figs. 7-9 and the elastic branch of
compaction-cemented): its table, compaction-seeds.csv, made from the runs of
experiments/paper/studies/compaction-seeds (OUT/runs/NAME/seedS-nN, NAME = compaction,
compaction-halfrate, compaction-cemented).

One row per sample (seed, disks), with the columns of both experiments side by side: the
cemented sample's modulus claim is a ratio to the loose sample's modulus of the same seed and
size, and the half-rate claim compares compaction with compaction-halfrate of that seed, so a
row is the natural unit (a pair of runs and its twin). The numbers are the report's own
(compaction.compaction_numbers and compaction.cemented_numbers, called on a folder that holds
the sample's runs under their experiment names, as `dembond paper` lays them out), so the
report and the study cannot disagree. A column of an experiment whose run is missing or did not
finish is empty. compaction.study_claims judges the table by the 95 % interval of each mean
(stats.py), one sample size at a time.

compaction-seeds.json beside the table says where it comes from (command, version, date).
"""

from __future__ import annotations

import csv
import json
import math
import re
import tempfile
from pathlib import Path

from . import common as c
from . import compaction as comp

EXPERIMENTS = ("compaction", "compaction-halfrate", "compaction-cemented")
TABLE = "compaction-seeds.csv"
PROVENANCE = "compaction-seeds.json"
_SAMPLE = re.compile(r"^seed(\d+)-n(\d+)$")


def finished(folder) -> bool:
    summary = Path(folder) / "summary.json"
    return summary.is_file() and json.loads(summary.read_text()).get("status") == "ok" \
        and (Path(folder) / "series.csv").is_file()


def samples(runs_dir) -> list[tuple[int, int]]:
    """The (seed, disks) of which compaction or compaction-cemented has a run folder, in order."""
    found = set()
    for name in ("compaction", "compaction-cemented"):
        folder = Path(runs_dir) / name
        if folder.is_dir():
            found |= {(int(m[1]), int(m[2])) for p in folder.iterdir() if (m := _SAMPLE.match(p.name))}
    return sorted(found, key=lambda s: (s[1], s[0]))


def _num(x):
    """A number for the table: NaN (an empty cell) for None."""
    if x is None:
        return math.nan
    return float(x)


def sample_row(runs_dir, seed: int, disks: int) -> dict | None:
    """The row of one sample (None if neither compaction nor compaction-cemented finished)."""
    runs = {name: Path(runs_dir) / name / f"seed{seed}-n{disks}" for name in EXPERIMENTS}
    ok = {name: finished(folder) for name, folder in runs.items()}
    if not (ok["compaction"] or ok["compaction-cemented"]):
        return None
    row = {"seed": seed, "disks": disks}
    with tempfile.TemporaryDirectory() as tmp:
        # the report's functions find an experiment's twins as siblings by name (compaction ->
        # compaction-halfrate, compaction-cemented -> compaction): a folder laid out as
        # `dembond paper` lays out its runs, with links to this sample's run folders
        here = Path(tmp)
        for name, folder in runs.items():
            if ok[name]:
                (here / name).symlink_to(folder.resolve(), target_is_directory=True)
        loose = comp.compaction_numbers(comp._series(here / "compaction"), comp.halfrate_series(here / "compaction")) \
            if ok["compaction"] else dict.fromkeys(("bond_share_early",))
        row.update({
            "bond_share_early": _num(loose.get("bond_share_early")),
            "contact_share_end": _num(loose.get("contact_share_end")),
            "permanent": _num(loose.get("permanent")),
            "stiffening": _num(loose.get("stiffening")),
            "broken_first": _num(loose.get("broken_first")),
            "broken_last": _num(loose.get("broken_last")),
            "broken_gain": _num(None if loose.get("broken_last") is None else loose["broken_last"] - loose["broken_first"]),
            "broken_never_falls": _num(None if loose.get("broken_rises") is None else _never_falls(here / "compaction")),
            "halfrate_diff": _num(loose.get("halfrate_diff")),
        })
        if ok["compaction-cemented"]:
            cem = here / "compaction-cemented"
            n = comp.cemented_numbers(cem)
            general = comp.compaction_numbers(comp._series(cem))
        else:
            n, general = {}, {}
        first_break, p_cement = n.get("first_break"), n.get("p_cement")
        row.update({
            "cemented_bonds_per_disk": _num(n.get("bonds_per_disk")),
            "cemented_p_cement": _num(p_cement),
            "cemented_modulus": _num(n.get("modulus")),
            "cemented_loose_modulus": _num(n.get("loose_modulus")),
            "cemented_modulus_ratio": _num(c.ratio(n.get("modulus"), n.get("loose_modulus"))),
            "cemented_first_break": _num(first_break),
            # empty where no bond breaks (the one-seed claim then holds; the study counts such seeds apart)
            "cemented_elastic_ratio": _num(c.ratio(first_break, p_cement)),
            "cemented_breaks": _num(None if not n else int(first_break is not None)),
            "cemented_bond_share_early": _num(general.get("bond_share_early")),
            "cemented_broken_gain": _num(None if general.get("broken_last") is None
                                         else general["broken_last"] - general["broken_first"]),
            "cemented_permanent": _num(comp._permanent_since_cementing(cem) if ok["compaction-cemented"] else None),
        })
    return row


def _never_falls(run_dir) -> int:
    """1 if the broken-bond count of the run never falls from one row to the next, else 0."""
    t = c.read_csv(Path(run_dir) / "series.csv", ("bonds_broken",))
    return int(c.is_increasing(t["bonds_broken"], strict=False))


def rows(runs_dir, only=None) -> list[dict]:
    """One row per sample (of those in `only`, a list of (seed, disks), if given)."""
    out = []
    for seed, disks in samples(runs_dir):
        if only is not None and (seed, disks) not in only:
            continue
        row = sample_row(runs_dir, seed, disks)
        if row is not None:
            out.append(row)
    return out


def summary_text(table_dir, provenance: dict) -> str:
    """compaction-seeds.md: where the table comes from and each study claim as the report
    shows it (n, mean, interval, verdict), from the files in table_dir."""
    lines = ["# Seed study of the compaction claims", "",
             f"Made by `{provenance.get('command', '?')}` ({provenance.get('version', '?')}, "
             f"{provenance.get('started', '?')}). Numbers: report/dembond_report/compaction.py "
             "(compaction_numbers, cemented_numbers) per run, table: compaction_study.py; intervals: "
             "Student's t, 95 %, over the seeds (stats.py). Verdict: reproduced when the whole interval "
             "agrees with the claim, not reproduced when the whole interval disagrees, undecided at this n "
             "otherwise.", ""]
    for title, specs in (("compaction (Figs. 7–9)", comp.STUDY_CLAIMS),
                         ("compaction-cemented (the elastic branch)", comp.CEMENTED_STUDY_CLAIMS)):
        lines += [f"## {title}", "", "| claim | measured | paper / threshold |", "|---|---|---|"]
        for cl in comp.study_claims(table_dir, specs, source=None):
            cells = (str(cl[k]).replace("|", "\\|") for k in ("quantity", "ours", "paper"))
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def write(runs_dir, out_dir, provenance: dict, only=None) -> list[dict]:
    """compaction-seeds.csv, compaction-seeds.json (the provenance) and summary.md of the runs
    under runs_dir (of the samples in `only`, if given), in out_dir; returns the rows (none:
    nothing is written)."""
    table = rows(runs_dir, only)
    if not table:
        return table
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with open(out_dir / TABLE, "w", newline="") as f:
        w = csv.DictWriter(f, list(table[0].keys()), lineterminator="\n")
        w.writeheader()
        for r in table:
            w.writerow({k: ("" if isinstance(v, float) and math.isnan(v) else f"{v:.6g}" if isinstance(v, float) else v)
                        for k, v in r.items()})
    (out_dir / PROVENANCE).write_text(json.dumps(provenance, indent=1) + "\n")
    (out_dir / "summary.md").write_text(summary_text(out_dir, provenance))
    return table


