"""Shear at constant mean stress, normally and over-consolidated, with and without bonds
(Figs. 10-13 and the paper's remark on unbonded samples).

Reads, in DIR/NAME/ (NAME = shear-nc, shear-oc, shear-nc-unbonded, shear-oc-unbonded):
  series.csv                 stage (compact / unload / shear), ev, p, tau, gamma
  clusters_before_shear.csv  optional: cluster, size, gyration_radius
  seeds.csv                  optional (shear-oc): seed, disks, peak_over_residual and the other
                             columns of experiments/paper/studies/seed-study, judged by interval
An over-consolidated run is set against its normally consolidated sibling (shear-oc ->
shear-nc, shear-oc-unbonded -> shear-nc-unbonded).
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from . import common as c
from . import stats as st

COLUMNS = ("ev", "p", "tau", "gamma")
RESIDUAL_SPAN = 0.30  # residual = mean tau over the last 30 % of the shear strain
SMOOTH = 20  # peaks are taken on a running mean over 1/20 of the shear rows
PAPER_PEAK = 1.25  # over-consolidated peak over the normally consolidated residual
PEAK_TOL = 0.10  # accepted: 1.25 +- 0.10 (1 +- 0.10 without bonds)
RESIDUAL_TOL = 0.10  # residuals equal within 10 %
LEVEL_TOL = 0.10  # "levels out": tau changes by < 10 % of the residual over its last 30 %
NO_PEAK = 1.10  # a "gradual rise" has its smoothed peak < 1.1 x the residual
SOFTENING_MIN = 1.05  # a peak and softening: smoothed peak > 1.05 x own residual
SERVO_TOL = 0.05  # mean stress held within 5 % (standard deviation over mean)


def counterpart(run_dir, to: str) -> Path:
    """The sibling of a shear run with the other consolidation: to = 'nc' or 'oc'."""
    name = Path(run_dir).name
    frm = "oc" if to == "nc" else "nc"
    return c.sibling(run_dir, name.replace(f"shear-{frm}", f"shear-{to}", 1))


def _series(run_dir):
    return c.read_csv(Path(run_dir) / "series.csv", COLUMNS)


def shear_stage(t):
    """The shear rows, with gamma counted from the start of the shear stage."""
    m = c.rows_where(t, "stage", "shear")
    s = {k: v[m] for k, v in t.items()}
    if len(s["gamma"]):
        s["gamma"] = s["gamma"] - s["gamma"][0]
    return s


def shear_numbers(t):
    """Residual, smoothed peak, start, levelling, volume change and servo quality of the
    shear stage (None where it has too few rows)."""
    s = shear_stage(t)
    g, tau, ev, p = s["gamma"], s["tau"], s["ev"], s["p"]
    res = dict.fromkeys(("residual", "peak", "gamma_peak", "start", "level", "dev", "servo", "gamma_max"))
    if len(g) < 3 or np.max(g) <= 0:
        return res
    gmax = float(np.max(g))
    tail = g >= (1 - RESIDUAL_SPAN) * gmax
    head = g <= 0.05 * gmax
    residual = float(np.mean(tau[tail]))
    smooth = c.running_mean(tau, max(1, len(tau) // SMOOTH))
    k = c.slope(g[tail], tau[tail])
    res.update(
        residual=residual, peak=float(np.max(smooth)), gamma_peak=float(g[int(np.argmax(smooth))]),
        start=float(np.mean(tau[head])),
        level=None if k is None else c.ratio(abs(k) * RESIDUAL_SPAN * gmax, residual),
        dev=float(ev[-1] - ev[0]), servo=c.ratio(float(np.std(p)), float(np.mean(p))),
        gamma_max=gmax)
    return res


def _nc_numbers(run_dir):
    path = counterpart(run_dir, "nc") / "series.csv"
    return shear_numbers(c.read_csv(path, COLUMNS)) if path.is_file() else None


def _clusters(run_dir):
    path = Path(run_dir) / "clusters_before_shear.csv"
    return c.read_csv(path, ("cluster", "size", "gyration_radius")) if path.is_file() else None


def compactness(clusters):
    """Mean gyration radius over sqrt(size) of the clusters of two or more disks (smaller is
    more compact)."""
    if clusters is None:
        return None
    m = clusters["size"] >= 2
    if not m.any():
        return None
    return float(np.mean(clusters["gyration_radius"][m] / np.sqrt(clusters["size"][m])))


# ------------------------------------------------------------------------- figures

STAGE_COLORS = {"compact": "tab:blue", "hold": "tab:green", "unload": "tab:orange", "shear": "tab:red"}


def _nc_reference(run_dir):
    """(folder, series) of the normally consolidated run an over-consolidated run is set
    against; (None, None) for a normally consolidated run or when that run is missing."""
    if "shear-oc" not in Path(run_dir).name:
        return None, None
    nc_dir = counterpart(run_dir, "nc")
    if not (nc_dir / "series.csv").is_file():
        return None, None
    return nc_dir, c.read_csv(nc_dir / "series.csv", COLUMNS)


def pressure_figure(run_dir, stem):
    """Figs. 10/12: p against ev by stage; beside it the volume change during shear."""
    t = _series(run_dir)
    s = shear_stage(t)
    nc_dir, nc = _nc_reference(run_dir)
    fig, axes = c.new_figure(1, 2, size=(11.5, 4.4))
    ax, bx = axes[0]
    for st in (dict.fromkeys(t["stage"]) if "stage" in t else [None]):
        m = c.rows_where(t, "stage", st)
        ax.plot(t["ev"][m], t["p"][m], color=STAGE_COLORS.get(st, "tab:gray"), label=st or "run")
    ax.set_xlabel("volumetric strain εv (compaction +)")
    ax.set_ylabel("mean stress p (Pa)")
    ax.set_title("pressure against volumetric strain")
    ax.legend(fontsize=8)
    for name, st, style in ((run_dir.name, s, dict(color="tab:red")),
                            (nc_dir.name if nc_dir else None, shear_stage(nc) if nc else None,
                             dict(color="0.5", ls="--"))):
        if st is not None and len(st["ev"]):
            bx.plot(st["gamma"], st["ev"] - st["ev"][0], label=name, **style)
    bx.axhline(0, color="k", lw=0.6)
    bx.set_xlabel("shear strain γ since the start of shear")
    bx.set_ylabel("change of εv in shear (+ = compaction)")
    bx.set_title("volume change during shear")
    bx.legend(fontsize=8)
    return c.save_figure(fig, run_dir, stem)


def shear_stress_figure(run_dir, stem):
    """Figs. 11/13: tau against gamma in shear, its running mean and residual; for an
    over-consolidated run also the normally consolidated curve and the paper's peak."""
    s = shear_stage(_series(run_dir))
    n = shear_numbers(_series(run_dir))
    nc_dir, nc = _nc_reference(run_dir)
    fig, axes = c.new_figure(size=(6.8, 4.4))
    ax = axes[0, 0]
    ax.plot(s["gamma"], s["tau"], color="tab:red", lw=1, label="τ, this run")
    if n["residual"] is not None:
        ax.plot(s["gamma"], c.running_mean(s["tau"], max(1, len(s["tau"]) // SMOOTH)),
                color="darkred", lw=1.8, label="running mean")
        ax.hlines(n["residual"], (1 - RESIDUAL_SPAN) * n["gamma_max"], n["gamma_max"], color="k", lw=2,
                  label="residual (last 30 % of γ)")
    if nc is not None:
        ns = shear_stage(nc)
        ax.plot(ns["gamma"], ns["tau"], color="0.55", lw=1, ls="--", label=f"τ, {nc_dir.name}")
        r = shear_numbers(nc)["residual"]
        if r is not None:
            ax.axhline(r, color="0.4", ls=":", lw=1.2, label=f"{nc_dir.name} residual")
            bonded = "unbonded" not in run_dir.name
            ax.axhline(PAPER_PEAK * r if bonded else r, color="tab:green", ls="-.", lw=1,
                       label="the paper's peak" if bonded else "the paper: no peak")
    ax.set_xlabel("shear strain γ since the start of shear")
    ax.set_ylabel("shear stress τ (Pa)")
    ax.set_title("shear stress against shear strain")
    ax.legend(fontsize=8)
    return c.save_figure(fig, run_dir, stem)


def shear_figures(run_dir, fig_pv: str, fig_tg: str):
    return c.draw_all(run_dir, functools.partial(pressure_figure, stem=fig_pv),
                      functools.partial(shear_stress_figure, stem=fig_tg), cluster_figure)


def cluster_figure(run_dir):
    """Histograms of cluster size and gyration radius before shear, this run beside its
    counterpart (normally / over-consolidated) when that has the file too."""
    mine = _clusters(run_dir)
    if mine is None:
        return []
    other_dir = counterpart(run_dir, "nc" if "shear-oc" in Path(run_dir).name else "oc")
    sets = [(Path(run_dir).name, mine)]
    other = _clusters(other_dir) if other_dir.is_dir() else None
    if other is not None:
        sets.append((other_dir.name, other))
    sets.sort(key=lambda x: x[0])  # nc before oc
    fig, axes = c.new_figure(1, 2, size=(11, 3.8))
    sizes = np.concatenate([d["size"] for _, d in sets])
    rg = np.concatenate([d["gyration_radius"] for _, d in sets])
    biggest = max(3, int(np.max(sizes))) if len(sizes) else 3
    size_bins = np.arange(1.5, biggest + 1.5) if biggest <= 40 else np.geomspace(1.5, biggest + 0.5, 30)
    rg_bins = np.linspace(0, max(np.max(rg), 1e-30) * 1.05, 16) if len(rg) else 10
    for k, (name, d) in enumerate(sets):
        kw = dict(alpha=0.55, label=f"{name} ({len(d['size'])} clusters)", color=f"C{k}")
        axes[0, 0].hist(d["size"], bins=size_bins, **kw)
        axes[0, 1].hist(d["gyration_radius"], bins=rg_bins, **kw)
    if biggest > 40:
        axes[0, 0].set_xscale("log")
    axes[0, 0].set_xlabel("cluster size (disks)")
    axes[0, 1].set_xlabel("gyration radius (m)")
    for ax in axes[0]:
        ax.set_ylabel("clusters")
        ax.legend(fontsize=8)
    axes[0, 0].set_title("clusters before shear: size")
    axes[0, 1].set_title("clusters before shear: gyration radius")
    return [c.save_figure(fig, run_dir, "clusters_before_shear")]


# ------------------------------------------------------------------------- claims

# The claims of the stored seed and size study (seeds.csv), decided per sample size by the
# 95 % interval of the mean over the seeds (stats.py): column, what the paper says, and how.
PEAK_CLAIM = ("peak_over_residual", "OC peak / NC residual",
              f"{PAPER_PEAK:g} ± {PEAK_TOL:g}",
              lambda lo, hi: st.decide_within(lo, hi, PAPER_PEAK - PEAK_TOL, PAPER_PEAK + PEAK_TOL))
DILATION_CLAIM = ("oc_dilation", "OC: −(change of εv) during shear", "> 0: dilates",
                  lambda lo, hi: st.decide_above(lo, hi, 0.0))
STUDY_CLAIMS = (
    PEAK_CLAIM,
    ("peak_over_residual", "OC peak / NC residual",
     "> 1: a peak above the residual", lambda lo, hi: st.decide_above(lo, hi, 1.0)),
    ("unbonded_peak_over_residual", "without bonds: OC peak / NC residual",
     f"1 ± {PEAK_TOL:g}: no effect of over-consolidation", lambda lo, hi: st.decide_within(lo, hi, 1 - PEAK_TOL, 1 + PEAK_TOL)),
    ("bonded_minus_unbonded", "OC peak / NC residual, bonded minus unbonded (paired by seed)",
     "> 0: the bonds make the peak", lambda lo, hi: st.decide_above(lo, hi, 0.0)),
    ("nc_dev", "NC: change of εv during shear", "> 0: volume decreases", lambda lo, hi: st.decide_above(lo, hi, 0.0)),
    DILATION_CLAIM,
)
# the study claims that shear-oc's own claims rest on (rest_on_study, by the same number): shown
# there, with the run's claim, and not again among the study's other claims
RESTED_CLAIMS = (PEAK_CLAIM, DILATION_CLAIM)


# The stored sensitivity studies of one bond choice each (experiments/paper/results/; the
# same seeds at 2000 disks as seeds.csv with that choice changed, docs/bond-model.md §7): file,
# the choice. The report shows their claims beside the study's, outside the verdict.
SENSITIVITY_STUDIES = (
    ("seeds-exact.csv", 'damage_law = "exact"'),
    ("seeds-ligament.csv", 'stress_measure = "ligament", T = 3000 J/m², damage_law = "exact"'),
)

# the seed and size study (experiments/paper/studies/seed-study) and where it comes from, kept in
# the run folders of the experiments whose claims read it (make_report.study_table puts a
# `dembond paper --full` study there in its place)
STUDY_FILES = ("seeds.csv", "seeds.json")


def seed_study_claims(run_dir, table="seeds.csv", choice=None):
    """The stored seed and size study (seeds.csv), if the run folder has it: for each sample
    size on its own (sizes are not pooled) and each claim, n, the mean, its 95 % interval and
    the verdict: reproduced, not reproduced, or undecided at this n. Only the largest sample's
    verdicts count (as in rest_on_study: at 244 disks the shear curves differ from those at
    2000, seed-study.md); the smaller samples' are given in words. The claims that shear-oc's
    own claims rest on (RESTED_CLAIMS) are left to rest_on_study. With `choice`, every claim
    for the sensitivity study in `table`: its verdicts are given in words but not counted in
    the experiment's (the paper's experiments are run with the default choices)."""
    path = Path(run_dir) / table
    if not path.is_file():
        return []
    source = st.study_source(Path(run_dir) / "seeds.json", "seeds.csv") if choice is None else \
        f"stored sensitivity study: experiments/paper/results/{table}"
    t = dict(c.read_csv(path, ("seed", "peak_over_residual")))
    if "unbonded_peak_over_residual" in t:
        t["bonded_minus_unbonded"] = t["peak_over_residual"] - t["unbonded_peak_over_residual"]
    if "oc_dev" in t:
        t["oc_dilation"] = -t["oc_dev"]
    if choice is not None:
        return st.study_claims(t, STUDY_CLAIMS, source, f"sensitivity study (outside the verdict), with {choice}: ",
                               counted=False)
    specs = [spec for spec in STUDY_CLAIMS if not any(spec is r for r in RESTED_CLAIMS)]
    return st.study_claims(t, specs, source, deciding=st.largest_size(t))


def sensitivity_claims(run_dir):
    """seed_study_claims of every stored sensitivity study the run folder has."""
    return [cl for table, choice in SENSITIVITY_STUDIES for cl in seed_study_claims(run_dir, table, choice)]


def _study_table(run_dir):
    """The seed and size study (seeds.csv) of a run folder as {column: array}, None without it."""
    path = Path(run_dir) / "seeds.csv"
    return dict(c.read_csv(path, ("seed", "disks"))) if path.is_file() else None


def rest_on_study(run_dir, claim, column, decide) -> list:
    """This run's `claim` as the verdict takes it, where the seed and size study of the run
    folder (seeds.csv) measures the same number in `column` (None: it does not), judged by
    decide(low, high) on its 95 % interval. The study's largest sample decides: at the paper's
    244 disks the shear curves differ from those at 2000 (seed-study.md), so this run's claim
    is then shown outside the verdict, saying whether the study agrees with it, and the smaller
    samples' claims are shown outside it too. Where the study lacks the column this run decides,
    and its claim says so; without the study, `claim` as it is."""
    table = _study_table(run_dir)
    if table is None:
        return [claim]
    largest = st.largest_size(table)
    rows = np.full(len(table["disks"]), True) if largest is None else table["disks"] == largest
    values = None if column is None or column not in table else np.asarray(table[column], dtype=float)
    if values is None or not np.any(np.isfinite(values[rows])):
        return [dict(claim, quantity=f"{claim['quantity']} (this run decides: the seed and size study, "
                                     "seeds.csv, does not measure it)")]
    _, _, lo, hi = st.mean_interval(values[rows])
    theirs, mine = decide(lo, hi), claim["holds"]
    size = "" if largest is None else f" at {largest:g} disks"
    against = ("it leaves it undecided at this n" if theirs is None else
               "it agrees" if mine is None or mine == theirs else "it contradicts this run")
    disks = c.summary_value(c.read_summary(run_dir), "disks") if (Path(run_dir) / "summary.json").is_file() else None
    run = "this run" if disks is None else f"this run ({c.fmt(disks)} disks)"
    said = "" if mine is None else f": {'holds' if mine else 'does not hold'}"
    source = st.study_source(Path(run_dir) / "seeds.json", "seeds.csv", column)
    aside = dict(c.claim(f"{claim['quantity']}, {run}{said}; outside the verdict, which rests on the seed and size "
                         f"study{size} ({against})", claim["ours"], claim["paper"], None),
                 rests_on=f"the seed and size study{size}")
    return [aside] + \
        st.study_claims(table, [(column, claim["quantity"], claim["paper"], decide)], source, deciding=largest)


def _nc_claims(run_dir, n, bonded):
    """The claims of a normally consolidated run; those the seed and size study measures too
    (its columns are named for the bonded run, with "unbonded_" before them without bonds)
    rest on it (rest_on_study)."""
    def column(name):
        return None if name is None else name if bonded else f"unbonded_{name}"

    rise, peak = c.ratio(n["residual"], n["start"]), c.ratio(n["peak"], n["residual"])
    specs = [
        (c.claim("residual τ (mean over the last 30 % of γ) / τ at the start of shear", rise,
                 "> 1: rises to a residual", c.above(rise, 1.0)), None, None),
        (c.claim("change of τ over the last 30 % of γ / residual", n["level"],
                 f"levels out (< {LEVEL_TOL:g})", c.below(n["level"], LEVEL_TOL)),
         "nc_level", lambda lo, hi: st.decide_below(lo, hi, LEVEL_TOL)),
    ]
    if bonded:
        specs.append((c.claim("smoothed peak τ / residual", peak, f"gradual rise, no peak (< {NO_PEAK:g})",
                              c.below(peak, NO_PEAK)),
                      "nc_peak_over_own_residual", lambda lo, hi: st.decide_below(lo, hi, NO_PEAK)))
    return [cl for claim, name, decide in specs for cl in rest_on_study(run_dir, claim, column(name), decide)]


def _oc_claims(run_dir, n, bonded):
    nc_dir = counterpart(run_dir, "nc")
    nc = _nc_numbers(run_dir)
    nc_res = None if nc is None else nc["residual"]
    missing = f" ({nc_dir.name} not run)" if nc is None else ""
    peak_nc = c.ratio(n["peak"], nc_res)
    if not bonded:
        return [c.claim(f"smoothed peak τ / residual of {nc_dir.name}", peak_nc,
                        f"1: over-consolidation has no effect (± {PEAK_TOL:g}){missing}",
                        c.within(peak_nc, 1.0, PEAK_TOL))]
    res_nc = c.ratio(n["residual"], nc_res)
    peak_own = c.ratio(n["peak"], n["residual"])
    # each with the study's column of the same number and its decision (rest_on_study)
    specs = [
        (c.claim(f"smoothed peak τ / residual of {nc_dir.name}", peak_nc,
                 f"{PAPER_PEAK:g}: peak 25 % above (± {PEAK_TOL:g}){missing}",
                 c.within(peak_nc, PAPER_PEAK, PEAK_TOL)), PEAK_CLAIM[0], PEAK_CLAIM[3]),
        (c.claim(f"residual τ / residual of {nc_dir.name}", res_nc,
                 f"1: softens to the same residual (± {RESIDUAL_TOL:g}){missing}",
                 c.within(res_nc, 1.0, RESIDUAL_TOL)),
         "oc_residual_over_nc", lambda lo, hi: st.decide_within(lo, hi, 1 - RESIDUAL_TOL, 1 + RESIDUAL_TOL)),
        (c.claim("smoothed peak τ / own residual", peak_own, f"> {SOFTENING_MIN:g}: peak, then softening",
                 c.above(peak_own, SOFTENING_MIN)),
         "oc_peak_over_own_residual", lambda lo, hi: st.decide_above(lo, hi, SOFTENING_MIN)),
    ]
    mine, theirs = compactness(_clusters(run_dir)), compactness(_clusters(nc_dir))
    if mine is not None and theirs is not None:
        specs.append((c.claim("cluster gyration radius / √size before shear, OC over NC",
                              c.ratio(mine, theirs), "< 1: more compact clusters after over-consolidation",
                              c.below(c.ratio(mine, theirs), 1.0)),
                      "compactness_oc_over_nc", lambda lo, hi: st.decide_below(lo, hi, 1.0)))
    return [cl for claim, column, decide in specs for cl in rest_on_study(run_dir, claim, column, decide)]


def make_claims(oc: bool, bonded: bool):
    def claims(run_dir):
        n = shear_numbers(_series(run_dir))
        sign, expected = (-1, "< 0: dilates") if oc else (1, "> 0: volume keeps decreasing")
        out = [c.claim("change of εv during shear", n["dev"],
                       expected if bonded else "no claim without bonds",
                       c.above(sign * n["dev"], 0.0) if bonded and n["dev"] is not None else None)]
        if bonded:  # the study's nc_dev / oc_dev is this number
            out = rest_on_study(run_dir, out[0], "oc_dev" if oc else "nc_dev",
                                (lambda lo, hi: st.decide_below(lo, hi, 0.0)) if oc else
                                (lambda lo, hi: st.decide_above(lo, hi, 0.0)))
        out += _oc_claims(run_dir, n, bonded) if oc else _nc_claims(run_dir, n, bonded)
        out.append(c.claim("servo: std / mean of p during shear", n["servo"],
                           f"constant mean stress (< {SERVO_TOL:g})", c.below(n["servo"], SERVO_TOL)))
        if oc and bonded:
            out += seed_study_claims(run_dir) + sensitivity_claims(run_dir)
        return out
    return claims


CLUSTER_CAPTION = ("Cluster sizes and gyration radii before shear, normally against "
                   "over-consolidated where both runs wrote them.")


def _experiment(name, figure, title, paper, *, oc, bonded, figs, stored=()):
    """A shear experiment; figs = ((label, stem) of the p-ev figure, (label, stem) of tau-gamma)."""
    (pv, fig_pv), (tg, fig_tg) = figs
    captions = {
        fig_pv: f"Our {pv}: pressure against volumetric strain by stage (left); volume change "
                "during shear (right).",
        fig_tg: f"Our {tg}: shear stress against shear strain in the shear stage, with the "
                "residual (mean over the last 30 % of γ).",
        "clusters_before_shear": CLUSTER_CAPTION}
    return c.Experiment(name, figure, title, paper,
                        lambda run_dir: shear_figures(run_dir, fig_pv, fig_tg),
                        make_claims(oc=oc, bonded=bonded), captions, tables=("seeds.csv",), stored=stored)


PAPER_FIGS = {"nc": (("Fig. 10", "fig10_pressure"), ("Fig. 11", "fig11_shear")),
              "oc": (("Fig. 12", "fig12_pressure"), ("Fig. 13", "fig13_shear")),
              "none": (("p–εv", "pressure"), ("τ–γ", "shear"))}

EXPERIMENTS = [
    _experiment(
        "shear-nc", "Figs. 10–11", "Shear at constant mean stress, normally consolidated",
        "A sample like that of Fig. 7 is compacted to a moderate mean stress and then sheared by equal "
        "and opposite strain rates on the periodic cell, a servo holding the mean stress constant. "
        "The volume goes on shrinking while it shears (Fig. 10), and the shear stress climbs gradually "
        "and levels off at a residual value (Fig. 11).",
        oc=False, bonded=True, figs=PAPER_FIGS["nc"],
        # the seed and size study: its nc_dev and nc_peak_over_own_residual are this run's numbers
        stored=STUDY_FILES),
    _experiment(
        "shear-oc", "Figs. 12–13", "Shear at constant mean stress, over-consolidated",
        "The same test after over-consolidation: compaction to a high pressure, unloading to the same "
        "moderate mean stress, then shear. Now the sample dilates (Fig. 12), and the shear stress "
        "climbs to a peak about 25 % above the residual of Fig. 11 before softening back to that "
        "residual (Fig. 13). The paper ties the peak to the more compact clusters that the "
        "over-consolidation leaves.",
        oc=True, bonded=True, figs=PAPER_FIGS["oc"],
        # the seed and size study (its peak_over_residual column is this experiment's ratio)
        stored=STUDY_FILES + tuple(table for table, _ in SENSITIVITY_STUDIES)),
    _experiment(
        "shear-nc-unbonded", "§3.2 (text)", "Normally consolidated shear without bonds",
        "No figure in the paper: the normally consolidated test of Figs. 10–11 without bonds, the "
        "reference for the next run. The paper says only that without bonds over-consolidation did "
        "not change the shear strength; this run gives the residual that claim is measured against.",
        oc=False, bonded=False, figs=PAPER_FIGS["none"],
        # the seed and size study, which measures none of this run's claims: they say so
        stored=STUDY_FILES),
    _experiment(
        "shear-oc-unbonded", "§3.2 (text)", "Over-consolidated shear without bonds",
        "No figure in the paper: the over-consolidated test of Figs. 12–13 without bonds. The paper "
        "reports that over-consolidation then has no effect on the shear strength: no peak above the "
        "normally consolidated residual.",
        oc=True, bonded=False, figs=PAPER_FIGS["none"]),
]

figures, claims, verdict = c.module_api(EXPERIMENTS)
