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

compaction-seeds.json beside the table says where it comes from (command, version, date);
compaction-rates.json the same for the rate table.

The rate study, compaction-rates.csv (one row per pair of rates and sample size): does the rate
change the compaction curve? Two runs of one sample at two rates differ by the rate's effect and
by the chaotic divergence of two trajectories of the same disks (a collapse of bonds comes a
little earlier or later), which is always there and does not vanish at any rate: the per-seed
max |dp| at equal ev (halfrate_diff, the single-run measure) is mostly that divergence (0.19 for a
rate change of 2 %, experiments/paper/results/rate-check.md). So the table compares the
seed-mean curves instead, paired by seed: each run's p averaged in bins of RATE_BIN in ev (the
compact stage; the bins that every run of the pair covers whole), d_s(bin) = p_s at rate a -
p_s at rate b; the rate effect is max over the bins of |mean_s d_s| / peak (peak: the mean over
the seeds of the largest p at rate a), with the 95 % interval (Student's t, stats.py) of the
seeds' d_s / peak in that bin. The same measure for a pair whose rates differ by 2 % (1 and
1.02) is the noise floor: what the measure gives where the rate cannot matter (the max over bins
picks the largest of the noisy bin means, so it is not zero).

Beside it, for information (the claim's verdict stays with the measure above): bins_bound, the
largest end, over all the bins, of each bin's own 95 % interval of d_s / peak, and the bin
(bins_bound_ev) where it is. The claim says that halving the rate moves p by < 5 % at every
equal ev; the measure above takes the interval of one bin, the one whose mean is largest, and
that choice makes its mean biased upward where there is no effect (the largest of many noisy
means) while its interval says nothing of the other bins, where the seeds may spread more. If
every bin's interval lies within +- 5 % (bins_bound < 0.05), each bin on its own is shown below
5 % (a per-bin 95 % bound, not a simultaneous one over the bins).
"""

from __future__ import annotations

import csv
import json
import math
import re
import tempfile
import tomllib
from pathlib import Path

import numpy as np

from . import common as c
from . import compaction as comp
from . import stats as st

EXPERIMENTS = ("compaction", "compaction-halfrate", "compaction-cemented")
TABLE = "compaction-seeds.csv"
PROVENANCE = "compaction-seeds.json"
_SAMPLE = re.compile(r"^seed(\d+)-n(\d+)$")

RATE_TABLE, RATE_PROVENANCE = comp.RATE_TABLE, comp.RATE_PROVENANCE
RATE_BIN = 0.01  # the bins of ev of the rate study's curves
RATE_REL_MIN = comp.RATE_REL_MIN
# the pairs of rate factors (times compaction.toml's rates) compared by default: the shipped rate
# against half of it (the claim), and against 1.02 times it (the noise floor)
PAIRS = ((1.0, 0.5), (1.0, 1.02))


def rate_run(factor: float) -> str:
    """The study's run folder name for compaction at `factor` times its rates: compaction,
    compaction-halfrate (the shipped file) or compaction-xF."""
    return {1.0: "compaction", 0.5: "compaction-halfrate"}.get(float(factor), f"compaction-x{float(factor):g}")


def rate_overrides(scenario, factor: float) -> list[str]:
    """`dembond run` --set options that run the scenario (compaction.toml) at `factor` times the
    cell rates of every stage, each stage's step cap divided by the factor."""
    with open(scenario, "rb") as f:
        stages = tomllib.load(f)["stage"]
    out = []
    for stage in stages:
        for key, value in stage.get("cell", {}).items():
            if key.startswith("rate_"):
                out += ["--set", f"stage.{stage['name']}.cell.{key}={value * factor!r}"]
        if "steps" in stage:
            out += ["--set", f"stage.{stage['name']}.steps={round(stage['steps'] / factor)}"]
    return out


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


def _binned_p(series, edges):
    """The mean p of the compact rows in each bin [edges[k], edges[k+1]) of ev."""
    k = comp._compact(series)
    idx = np.searchsorted(edges, k["ev"], side="right") - 1
    out = np.full(len(edges) - 1, np.nan)
    for b in range(len(out)):
        m = idx == b
        if m.any():
            out[b] = float(np.mean(k["p"][m]))
    return out


def rate_pair(runs_dir, disks: int, a: float, b: float, seeds=None, width: float = RATE_BIN) -> dict | None:
    """The row of the rate study for rate factors a and b at `disks` (the seeds with both runs
    finished, of `seeds` if given), or None without one such seed: the rate effect (module
    docstring) with its interval, where it is, and the per-seed pointwise measure for comparison."""
    found = [s for s, n in samples(runs_dir) if n == disks and (seeds is None or s in seeds)
             and all(finished(Path(runs_dir) / rate_run(f) / f"seed{s}-n{disks}") for f in (a, b))]
    if not found:
        return None
    series = {(s, f): comp._series(Path(runs_dir) / rate_run(f) / f"seed{s}-n{disks}") for s in found for f in (a, b)}
    comp_ev = [comp._compact(t)["ev"] for t in series.values()]
    lo, hi = max(float(np.min(e)) for e in comp_ev), min(float(np.max(e)) for e in comp_ev)
    start = math.ceil(lo / width - 1e-9)
    count = math.floor(hi / width + 1e-9) - start
    row = {"disks": disks, "rate": a, "other_rate": b, "seeds": len(found), "bin": width}
    if count < 1:
        return None
    edges = width * (start + np.arange(count + 1))
    d = np.array([_binned_p(series[(s, a)], edges) - _binned_p(series[(s, b)], edges) for s in found])
    peak = float(np.mean([np.max(comp._compact(series[(s, a)])["p"]) for s in found]))
    mean_a = np.nanmean([_binned_p(series[(s, a)], edges) for s in found], axis=0)
    mean_d = np.nanmean(d, axis=0) / peak
    k = int(np.nanargmax(np.abs(mean_d)))
    sign = 1.0 if mean_d[k] >= 0 else -1.0
    n, mean, m_lo, m_hi = st.mean_interval(sign * d[:, k] / peak)
    # beside the claim's measure: the largest end, over all the bins, of the bins' own 95 %
    # intervals of d_s / peak (module docstring: every bin's interval lies within +- this)
    ends = [max(abs(lo_k), abs(hi_k)) for _, _, lo_k, hi_k in (st.mean_interval(d[:, j] / peak) for j in range(count))
            if math.isfinite(lo_k) and math.isfinite(hi_k)]
    pointwise = [comp.compaction_numbers(series[(s, a)], series[(s, b)])["halfrate_diff"] for s in found]
    row.update({
        "ev_range": float(edges[-1] - edges[0]),
        "peak": peak,
        "effect": mean, "effect_lo": m_lo, "effect_hi": m_hi,
        "ev_at": float(0.5 * (edges[k] + edges[k + 1])),
        # the sign of (p at rate a - p at rate b) at that bin, and how many seeds share it
        "sign": sign, "seeds_same_sign": int(np.sum(sign * d[:, k] > 0)),
        # the systematic part where p is small next to the peak: the median over the bins with a
        # seed-mean p of at least RATE_REL_MIN of the seed-mean difference over the seed-mean p
        "rel_median": float(np.median(mean_d[mean_a >= RATE_REL_MIN] * peak / mean_a[mean_a >= RATE_REL_MIN]))
        if np.any(mean_a >= RATE_REL_MIN) else math.nan,
        "pointwise_mean": float(np.mean([x for x in pointwise if x is not None])) if any(x is not None for x in pointwise)
        else math.nan,
        "bins_bound": max(ends) if ends else math.nan,
        "bins_bound_ev": float(0.5 * (edges[int(np.argmax(ends))] + edges[int(np.argmax(ends)) + 1])) if ends and
        len(ends) == count else math.nan,
    })
    return row


def rate_rows(runs_dir, pairs=PAIRS, only=None) -> list[dict]:
    """One row of the rate study per sample size and pair (a, b) of rate factors that has runs."""
    sizes = sorted({n for _, n in samples(runs_dir) if only is None or any(n == m for _, m in only)})
    out = []
    for disks in sizes:
        seeds = None if only is None else sorted(s for s, m in only if m == disks)
        for a, b in pairs:
            row = rate_pair(runs_dir, disks, a, b, seeds)
            if row is not None:
                out.append(row)
    return out


def _write_csv(path, table):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, list(table[0].keys()), lineterminator="\n")
        w.writeheader()
        for r in table:
            w.writerow({k: ("" if isinstance(v, float) and math.isnan(v) else f"{v:.6g}" if isinstance(v, float) else v)
                        for k, v in r.items()})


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
    rate = comp.rate_claims(table_dir, source=None)
    if rate:
        lines += ["## the rate study (compaction-rates.csv)", "", "| claim | measured | paper / threshold |", "|---|---|---|"]
        for cl in rate:
            cells = (str(cl[k]).replace("|", "\\|") for k in ("quantity", "ours", "paper"))
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def write(runs_dir, out_dir, provenance: dict, only=None, pairs=PAIRS) -> list[dict]:
    """compaction-seeds.csv, compaction-rates.csv (the pairs of rate factors that have runs),
    compaction-seeds.json and compaction-rates.json (the provenance, for each) and summary.md of the runs under runs_dir (of
    the samples in `only`, if given), in out_dir; returns the rows of compaction-seeds.csv (none:
    nothing is written)."""
    table = rows(runs_dir, only)
    if not table:
        return table
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    _write_csv(out_dir / TABLE, table)
    rates = rate_rows(runs_dir, pairs, only)
    for path in (out_dir / RATE_TABLE, out_dir / RATE_PROVENANCE):
        path.unlink(missing_ok=True)
    if rates:
        _write_csv(out_dir / RATE_TABLE, rates)
        # its own copy of the provenance: the two tables may be stored from different studies
        (out_dir / RATE_PROVENANCE).write_text(json.dumps(provenance, indent=1) + "\n")
    (out_dir / PROVENANCE).write_text(json.dumps(provenance, indent=1) + "\n")
    (out_dir / "summary.md").write_text(summary_text(out_dir, provenance))
    return table


