"""Isotropic compaction of a bonded random assembly (Figs. 7-9).

Reads, in DIR/compaction/:
  series.csv   stage (compact / unload), ev, p, p_contact, p_bond, bonds_intact, bonds_broken, clusters
  snapshots    first and last frame (snapshots.pvd, else snapshots/*.vtp by name): radius,
               cluster, intact_fraction of the bond lines, cell_h and periodic
  optional     the same compaction at half the strain rate: DIR/compaction-halfrate/series.csv
               or DIR/compaction/halfrate/series.csv (ev, p, stage)
  optional     compaction-seeds.csv and .json (both sections): the seed study of these claims
               (experiments/paper/studies/compaction-seeds, compaction_study.py), judged by interval
  optional     compaction-rates.csv and .json (compaction): the same study's rate effect, the seed-mean
               curves at two rates compared (compaction_study.rate_pair); it decides the
               quasi-static claim, against the noise floor of a 2 % change of the rate
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import common as c
from . import stats as st

COLUMNS = ("ev", "p", "p_contact", "p_bond", "bonds_intact", "bonds_broken", "clusters")
EARLY = 0.10  # the first 10 % of the compaction's strain range
PERMANENT_MIN = 0.5  # permanent strain after unloading, as a share of the largest strain
STIFFENING_MIN = 1.5  # tangent in the last fifth over the tangent in the middle fifth
QUASI_STATIC_TOL = 0.05  # half the rate: the seed-mean p at equal ev within 5 % of the peak pressure
RATE_TABLE, RATE_PROVENANCE = "compaction-rates.csv", "compaction-rates.json"
NOISE_FACTOR = 1.02  # the rate study's noise pair: the shipped rate against 1.02 times it
RATE_REL_MIN = 1e4  # Pa: the bins whose relative difference the rate study's rel_median counts


def _series(run_dir):
    return c.read_csv(Path(run_dir) / "series.csv", COLUMNS)


def _compact(t):
    m = c.rows_where(t, "stage", "compact")
    return {k: v[m] for k, v in t.items()}


def halfrate_series(run_dir):
    """The same compaction at half the strain rate, if the run has one: the sibling folder
    NAME-halfrate or the sub-folder halfrate/."""
    for path in (c.sibling(run_dir, Path(run_dir).name + "-halfrate") / "series.csv",
                 Path(run_dir) / "halfrate" / "series.csv"):
        if path.is_file():
            return c.read_csv(path, ("ev", "p"))
    return None


def initial_figure(run_dir):
    """Fig. 7: the first snapshot, each bond's line as long as its intact part."""
    fig, axes = c.new_figure(size=(6.4, 6.6))
    c.draw_assembly(axes[0, 0], c.snapshot(run_dir, 0), bond_length="intact", bond_width=2.0,
                    title="initial assembly; bond lines shortened by their crack")
    return c.save_figure(fig, run_dir, "fig07_initial", svg=False)


def pressure_figure(run_dir):
    """Fig. 8: p and its contact and bond parts against ev; bonds and clusters beside."""
    t = _series(run_dir)
    half = halfrate_series(run_dir)
    fig, axes = c.new_figure(1, 2, size=(11.5, 4.4), gridspec_kw={"width_ratios": [3, 2]})
    ax, bx = axes[0]
    for col, color, label in (("p", "k", "total p"), ("p_contact", "tab:blue", "contacts"),
                              ("p_bond", "tab:red", "bonds")):
        ax.plot(t["ev"], t[col], color=color, label=label, lw=1.4 if col == "p" else 1.1)
    if half is not None:
        ax.plot(half["ev"], half["p"], color="0.5", ls="--", lw=1, label="total p, half the rate")
    unload = np.nonzero(~c.rows_where(t, "stage", "compact"))[0]
    if len(unload):
        ax.axvline(t["ev"][unload[0]], color="0.6", ls=":", lw=1)
        ax.annotate("unload", (t["ev"][unload[0]], ax.get_ylim()[1]), ha="right", va="top",
                    fontsize=8, color="0.4")
    ax.set_xlabel("volumetric strain εv (compaction +)")
    ax.set_ylabel("pressure (Pa)")
    ax.set_title("pressure and its parts")
    ax.legend(fontsize=8)
    for col, color in (("bonds_broken", "tab:red"), ("bonds_intact", "tab:green"), ("clusters", "tab:purple")):
        bx.plot(t["ev"], t[col], color=color, label=col.replace("_", " "))
    bx.set_xlabel("volumetric strain εv")
    bx.set_ylabel("count")
    bx.set_title("bonds and clusters")
    bx.legend(fontsize=8)
    return c.save_figure(fig, run_dir, "fig08_pressure")


def final_figure(run_dir):
    """Fig. 9: the last snapshot with each cluster's number in its disks."""
    last = c.snapshot(run_dir, -1)
    fig, axes = c.new_figure(size=(6.4, 6.6))
    c.draw_assembly(axes[0, 0], last, disk_colors=c.cluster_colors(last.cluster),
                    label_clusters=True, bond_color="0.25", bond_width=1.0,
                    title="final assembly; cluster numbers in bonded disks")
    return c.save_figure(fig, run_dir, "fig09_final", svg=False)


def compaction_figures(run_dir):
    return c.draw_all(run_dir, initial_figure, pressure_figure, final_figure)


def _window(ev, lo, hi, ev0, ev1):
    return (ev >= ev0 + lo * (ev1 - ev0)) & (ev <= ev0 + hi * (ev1 - ev0))


def compaction_numbers(t, half=None):
    """The numbers behind the claims of Figs. 7-9 (None where the data cannot say)."""
    k = _compact(t)
    ev, p = k["ev"], k["p"]
    res = dict.fromkeys(("bond_share_early", "contact_share_end", "permanent", "stiffening",
                         "broken_rises", "broken_first", "broken_last", "halfrate_diff"))
    if len(ev) < 2:
        return res
    ev0, i_max = float(ev[0]), int(np.argmax(ev))
    ev1 = float(ev[i_max])
    early = _window(ev, 0.0, EARLY, ev0, ev1) & (p > 0)
    res["bond_share_early"] = c.ratio(float(np.sum(k["p_bond"][early])), float(np.sum(p[early]))) \
        if early.any() else None
    res["contact_share_end"] = c.ratio(k["p_contact"][i_max], p[i_max])
    if "stage" in t and (t["stage"] == "unload").any():
        ev_end = float(t["ev"][t["stage"] == "unload"][-1])
        res["permanent"] = c.ratio(ev_end, float(np.max(t["ev"])))
    middle = _window(ev, 0.4, 0.6, ev0, ev1)
    last = _window(ev, 0.8, 1.0, ev0, ev1)
    res["stiffening"] = c.ratio(c.slope(ev[last], p[last]), c.slope(ev[middle], p[middle]))
    broken = t["bonds_broken"]
    res["broken_rises"] = bool(c.is_increasing(broken, strict=False) and broken[-1] > broken[0])
    res["broken_first"], res["broken_last"] = float(broken[0]), float(broken[-1])
    if half is not None:
        h = _compact(half)
        order = np.argsort(h["ev"])
        lo, hi = max(ev0, float(np.min(h["ev"]))), min(ev1, float(np.max(h["ev"])))
        common = (ev >= lo) & (ev <= hi)
        if common.sum() >= 2 and np.max(np.abs(p)) > 0:
            p_half = np.interp(ev[common], h["ev"][order], h["p"][order])
            res["halfrate_diff"] = float(np.max(np.abs(p[common] - p_half)) / np.max(np.abs(p)))
    return res


def compaction_claims(run_dir):
    n = compaction_numbers(_series(run_dir), halfrate_series(run_dir))
    out = [
        c.claim(f"p_bond / p over the first {EARLY:.0%} of the compaction", n["bond_share_early"],
                "> 0.5: at first the bonds carry the load", c.above(n["bond_share_early"], 0.5)),
        c.claim("p_contact / p at the largest compaction", n["contact_share_end"],
                "> 0.5: contacts take over", c.above(n["contact_share_end"], 0.5)),
        c.claim("εv after unloading / largest εv", n["permanent"],
                f"large permanent compaction (> {PERMANENT_MIN:g})", c.above(n["permanent"], PERMANENT_MIN)),
        c.claim("tangent dp/dεv, last fifth / middle fifth of the compaction", n["stiffening"],
                f"stiffens at the end (> {STIFFENING_MIN:g})", c.above(n["stiffening"], STIFFENING_MIN)),
        c.claim("bonds broken, start → end (never falls)",
                f"{c.fmt(n['broken_first'])} → {c.fmt(n['broken_last'])}", "bonds break as it compacts",
                n["broken_rises"]),
    ]
    if n["halfrate_diff"] is not None:
        # information: one run's pointwise difference is mostly the chaotic divergence of two
        # trajectories of the same sample (the rate study below decides the claim)
        out.append(c.claim("max |Δp| at equal εv with half the strain rate / peak p, this run (pointwise: "
                           "mostly the divergence of two trajectories, not the rate)", n["halfrate_diff"],
                           "(information; the rate study decides)", None))
    return out + study_claims(run_dir, STUDY_CLAIMS) + rate_claims(run_dir)


# The seed study of these claims (compaction-seeds.csv, compaction_study.py), decided per sample
# size by the 95 % interval of the mean over the seeds (stats.py), with the thresholds of the
# one-seed claims: column, quantity, what the paper says, how (None: shown, not decided).
STUDY_TABLE, STUDY_PROVENANCE = "compaction-seeds.csv", "compaction-seeds.json"


def _above(limit):
    return lambda lo, hi: st.decide_above(lo, hi, limit)


def _below(limit):
    return lambda lo, hi: st.decide_below(lo, hi, limit)


STUDY_CLAIMS = (
    ("bond_share_early", f"p_bond / p over the first {EARLY:.0%} of the compaction",
     "> 0.5: at first the bonds carry the load", _above(0.5)),
    ("contact_share_end", "p_contact / p at the largest compaction", "> 0.5: contacts take over", _above(0.5)),
    ("permanent", "εv after unloading / largest εv", f"large permanent compaction (> {PERMANENT_MIN:g})",
     _above(PERMANENT_MIN)),
    ("stiffening", "tangent dp/dεv, last fifth / middle fifth of the compaction",
     f"stiffens at the end (> {STIFFENING_MIN:g})", _above(STIFFENING_MIN)),
    ("broken_gain", "bonds broken during the run (end − start)", "> 0: bonds break as it compacts", _above(0.0)),
    ("halfrate_diff", "max |Δp| at equal εv with half the strain rate / peak p, per seed (pointwise: "
     "mostly the divergence of two trajectories)", "(information; the rate study decides)", None),
)


def decide_rate_effect(lo, hi, floor_hi, tol=QUASI_STATIC_TOL):
    """The claim "the rate effect is below tol", from its 95 % interval (lo, hi) and the upper
    end of the noise floor's (None: no noise pair): True when the whole interval is below tol;
    False when the whole interval is above tol and above the floor's interval (a change the
    noise of the measure cannot make); None otherwise."""
    if not (c.finite(lo) and c.finite(hi)):
        return None
    if hi < tol:
        return True
    if lo > tol and floor_hi is not None and c.finite(floor_hi) and lo > floor_hi:
        return False
    return None


def _rate(x) -> str:
    return f"{x:g}/s"


def _kept_rows(provenance) -> dict:
    """{(rate, other_rate): label} of the rows of a stored rate table that an extended study kept
    from an earlier one (its json's "kept_rows": their runs were not kept, so they could not be
    made again), each labelled with the earlier study's date and version."""
    try:
        kept = json.loads(Path(provenance).read_text()).get("kept_rows") or {}
    except (OSError, ValueError):
        return {}
    frm = kept.get("from", {})
    label = (f"stored study, {str(frm.get('started', '?'))[:10]}, {frm.get('version', '?')}: "
             f"experiments/paper/results/{RATE_TABLE}, a row kept from an earlier study")
    return {tuple(float(x) for x in pair.split(":")): label for pair in kept.get("pairs", ())}


def rate_claims(run_dir, source="file"):
    """The rate study (compaction-rates.csv), if the run folder has it: per sample size, the
    shipped rate against half of it (the quasi-static claim, decided by decide_rate_effect
    against the noise pair's floor), and every other pair as information. source as for
    study_claims."""
    path = Path(run_dir) / RATE_TABLE
    if not path.is_file():
        return []
    kept = _kept_rows(Path(run_dir) / RATE_PROVENANCE) if source == "file" else {}
    if source == "file":
        source = st.study_source(Path(run_dir) / RATE_PROVENANCE, RATE_TABLE)
    t = c.read_csv(path, ("disks", "rate", "other_rate", "seeds", "effect", "effect_lo", "effect_hi", "ev_at", "sign"))
    out = []
    for disks in sorted(set(t["disks"].tolist())):
        here = np.nonzero(t["disks"] == disks)[0]
        noise = [i for i in here if t["rate"][i] == 1.0 and t["other_rate"][i] == NOISE_FACTOR]
        floor_hi = float(t["effect_hi"][noise[0]]) if noise else None
        for i in here:
            a, b = float(t["rate"][i]), float(t["other_rate"][i])
            n, eff, lo, hi = int(t["seeds"][i]), float(t["effect"][i]), float(t["effect_lo"][i]), float(t["effect_hi"][i])
            higher = "the faster" if (t["sign"][i] > 0) == (a > b) else "the slower"
            label = kept.get((a, b), source)
            where = "" if label is None else f" ({label})"
            short = (f"max over εv of |seed-mean p at {_rate(a)} − at {_rate(b)}| / peak p (bins of "
                     f"{c.fmt(float(t['bin'][i])) if 'bin' in t else '?'} in εv, paired by seed), {n} seeds at "
                     f"{disks:g} disks")
            quantity = short + where
            ours = f"{c.fmt(eff)}, 95 % interval {c.fmt(lo)} to {c.fmt(hi)}, at εv = {c.fmt(float(t['ev_at'][i]))}, " \
                   f"{higher} rate higher"
            if "seeds_same_sign" in t:
                ours += f" in {int(t['seeds_same_sign'][i])} of {n} seeds"
            if "rel_median" in t and c.finite(float(t["rel_median"][i])):
                ours += f"; where p ≥ {RATE_REL_MIN / 1e3:g} kPa the mean curves differ by a median {c.fmt(float(t['rel_median'][i]))} of p"
            if "bins_bound" in t and c.finite(float(t["bins_bound"][i])):
                ours += (f"; every bin's own 95 % interval within ± {c.fmt(float(t['bins_bound'][i]))} of the peak"
                         + (f" (the widest at εv = {c.fmt(float(t['bins_bound_ev'][i]))})"
                            if "bins_bound_ev" in t and c.finite(float(t["bins_bound_ev"][i])) else ""))
            if a == 1.0 and b == 0.5:
                holds = decide_rate_effect(lo, hi, floor_hi)
                floor = "no noise pair" if floor_hi is None else f"noise floor (1/s against {NOISE_FACTOR:g}/s) " \
                    f"{c.fmt(float(t['effect'][noise[0]]))} ({c.fmt(float(t['effect_lo'][noise[0]]))} to {c.fmt(floor_hi)})"
                out.append(c.claim(quantity, f"{ours}; {floor}: {st.VERDICT_WORDS[holds]}",
                                   f"quasi-static: halving the rate moves the curve by < {QUASI_STATIC_TOL:.0%} "
                                   "(and more than the noise floor to fail)", holds, short=short, undecided=True))
            else:
                what = "the noise floor (a 2 % change of the rate)" if i in noise else "halving a lower rate" \
                    if b == 0.5 * a else "information"
                out.append(c.claim(quantity, ours, f"({what})", None, short=short))
    return out


# compaction-cemented: cemented at rest under a small pressure, then compacted (an elastic branch)
ELASTIC_MIN = 10.0  # the first bond breaks at more than 10 x the cementing pressure
MODULUS_MIN = 10.0  # the initial modulus is more than 10 x that of the loose bonded sample


def _initial_modulus(t):
    """dp/dεv of the compact stage before its first bond breaks (at least its first three
    rows), and the pressure at that first break (None if none breaks)."""
    k = _compact(t)
    if len(k["ev"]) < 3:
        return None, None
    broke = np.nonzero(k["bonds_broken"] > k["bonds_broken"][0])[0]
    end = max(3, int(broke[0])) if len(broke) else len(k["ev"])
    first_break = float(k["p"][broke[0]]) if len(broke) else None
    return c.slope(k["ev"][:end], k["p"][:end]), first_break


def early_modulus(t):
    """dp/dεv over the first EARLY share of the compact stage's strain range."""
    k = _compact(t)
    if len(k["ev"]) < 2:
        return None
    early = _window(k["ev"], 0.0, EARLY, float(k["ev"][0]), float(np.max(k["ev"])))
    return c.slope(k["ev"][early], k["p"][early])


def cemented_numbers(run_dir):
    t = _series(run_dir)
    summary = c.read_summary(run_dir)
    m = c.rows_where(t, "stage", "compact")
    first = int(np.nonzero(m)[0][0]) if m.any() else None
    res = {"bonds_per_disk": None, "p_cement": None, "modulus": None, "first_break": None, "loose_modulus": None}
    if first is None:
        return res
    # bonds per disk: each bond counts for both its disks (the bond network's coordination)
    res["bonds_per_disk"] = c.ratio(2.0 * float(t["bonds_intact"][first]), float(summary.get("disks") or 0))
    res["p_cement"] = float(t["p"][first - 1]) if first > 0 else None
    res["modulus"], res["first_break"] = _initial_modulus(t)
    loose = c.sibling(run_dir, "compaction") / "series.csv"
    if loose.is_file():
        res["loose_modulus"] = early_modulus(c.read_csv(loose, COLUMNS))
    return res


def cemented_claims(run_dir):
    n = cemented_numbers(run_dir)
    general = compaction_numbers(_series(run_dir))
    return [
        c.claim("bonds per disk (2 x bonds / disks) when cemented", n["bonds_per_disk"],
                "(compaction: 2.3, cemented loose at set-up)", None),
        c.claim("p_bond / p over the first 10 % of the compaction", general["bond_share_early"],
                "> 0.5: the bonds carry the load first", c.above(general["bond_share_early"], 0.5)),
        c.claim("p at the first bond break / cementing pressure",
                c.ratio(n["first_break"], n["p_cement"]) if n["first_break"] is not None else "no bond breaks",
                f"an elastic branch (> {ELASTIC_MIN:g})",
                c.above(c.ratio(n["first_break"], n["p_cement"]), ELASTIC_MIN) if n["first_break"] is not None else True),
        c.claim("initial modulus dp/dεv (Pa) / that of the loose sample (compaction)",
                f"{c.fmt(n['modulus'])} / {c.fmt(n['loose_modulus'])}", f"stiffer (> {MODULUS_MIN:g}x)",
                c.above(c.ratio(n["modulus"], n["loose_modulus"]), MODULUS_MIN)),
        c.claim("bonds broken, start → end (never falls)",
                f"{c.fmt(general['broken_first'])} → {c.fmt(general['broken_last'])}", "bonds break as it compacts",
                general["broken_rises"]),
        c.claim("εv after unloading / largest εv (over the compaction from cementing)",
                _permanent_since_cementing(run_dir), "(compaction: a large permanent part)", None),
    ] + study_claims(run_dir, CEMENTED_STUDY_CLAIMS)


# The study's claims of compaction-cemented (its columns of compaction-seeds.csv): a seed in
# which no bond breaks has no elastic ratio (the one-seed claim then holds; cemented_breaks
# counts the seeds that have one).
CEMENTED_STUDY_CLAIMS = (
    ("cemented_bonds_per_disk", "bonds per disk (2 x bonds / disks) when cemented",
     "(compaction: 2.3, cemented loose at set-up)", None),
    ("cemented_bond_share_early", "p_bond / p over the first 10 % of the compaction",
     "> 0.5: the bonds carry the load first", _above(0.5)),
    ("cemented_elastic_ratio", "p at the first bond break / cementing pressure (seeds in which a bond breaks)",
     f"an elastic branch (> {ELASTIC_MIN:g})", _above(ELASTIC_MIN)),
    ("cemented_modulus_ratio", "initial modulus dp/dεv / that of the loose sample of the same seed (compaction)",
     f"stiffer (> {MODULUS_MIN:g}x)", _above(MODULUS_MIN)),
    ("cemented_broken_gain", "bonds broken during the run (end − start)", "> 0: bonds break as it compacts", _above(0.0)),
    ("cemented_permanent", "εv after unloading / largest εv (over the compaction from cementing)",
     "(compaction: a large permanent part)", None),
)


def study_claims(run_dir, specs, source="file"):
    """The stored seed study (compaction-seeds.csv), if the run folder has it: per sample size
    and claim of `specs`, n, the mean, its 95 % interval and the verdict (stats.study_claims).
    source: "file" labels the claims from compaction-seeds.json; None leaves the label out."""
    path = Path(run_dir) / STUDY_TABLE
    if not path.is_file():
        return []
    if source == "file":
        source = st.study_source(Path(run_dir) / STUDY_PROVENANCE, STUDY_TABLE)
    return st.study_claims(c.read_csv(path, ("seed", "disks")), specs, source)


def _permanent_since_cementing(run_dir):
    t = _series(run_dir)
    m = c.rows_where(t, "stage", "compact")
    u = c.rows_where(t, "stage", "unload")
    if not m.any() or not u.any():
        return None
    ev0 = float(t["ev"][np.nonzero(m)[0][0]])
    return c.ratio(float(t["ev"][u][-1]) - ev0, float(np.max(t["ev"][m])) - ev0)


EXPERIMENTS = [
    c.Experiment(
        "compaction", "Figs. 7–9", "Isotropic compaction of a bonded random assembly",
        "244 equal disks lie at random in a periodic cell; every pair closer than half a radius is "
        "bonded, each bond with an initial crack of 20 to 90 % of its width (Fig. 7 draws each bond "
        "shortened by its damage). Compacted isotropically, the pressure against volumetric strain "
        "(Fig. 8) looks like an alluvium's: an elastic start carried at first by the bonds alone, then "
        "a large permanent loss of volume as bonds break and contacts take over the load, and finally "
        "stiffening. Fig. 9 shows the clusters of bonded disks that remain, each numbered.",
        compaction_figures, compaction_claims,
        {"fig07_initial": "Our Fig. 7: the initial assembly; each bond's line is as long as the "
                          "intact part of the bond, centred on its midpoint.",
         "fig08_pressure": "Our Fig. 8: pressure against volumetric strain with its contact and bond "
                           "parts (left); broken and intact bonds and clusters (right).",
         "fig09_final": "Our Fig. 9: the final assembly; disks of one cluster share a colour and "
                        "carry its number."},
        # the seed study (experiments/paper/studies/compaction-seeds), shown in both sections
        tables=(STUDY_TABLE, RATE_TABLE), stored=(STUDY_TABLE, STUDY_PROVENANCE, RATE_TABLE, RATE_PROVENANCE)),
    c.Experiment(
        "compaction-cemented", "Figs. 7–9, elastic branch", "Isotropic compaction of an assembly cemented after compaction",
        "Not an experiment of the paper: the sample of Figs. 7–9 is first compacted without bonds to "
        "10 kPa and brought to rest, then cemented by the same rule and compacted to 20 MPa and "
        "unloaded. It asks whether bonds formed in a packing that already carries its contacts give "
        "the elastic start the paper describes, which the loose bonded sample does not show (its first "
        "bond breaks at a few kPa).",
        compaction_figures, cemented_claims,
        {"fig07_initial": "The assembly at its first frame (still unbonded: it is cemented later).",
         "fig08_pressure": "Pressure against volumetric strain: the unbonded compaction to 10 kPa, the "
                           "rest, then the cemented compaction (nearly vertical) and its unloading.",
         "fig09_final": "The final assembly; disks of one cluster share a colour."},
        tables=(STUDY_TABLE,), stored=(STUDY_TABLE, STUDY_PROVENANCE)),
]

figures, claims, verdict = c.module_api(EXPERIMENTS)
