"""A stress wave through a bonded deposit (Figs. 14-17).

Reads, in DIR/NAME/:
  wave-soft, wave-stiff  series.csv: time, vy_region_1 ... vy_region_6;
                         summary.json: regions [{name, xmin, xmax, ymin, ymax}] (name holding the
                         region number, e.g. region_1), boundary_velocity (optional, else the
                         region-1 plateau), expected_wave_speed (optional); first snapshot
  wave-breakable         series.csv: time, vy_region_2_strong, vy_region_2_intermediate,
                         vy_region_2_weak; the weak run's breaks.csv (x, y, mode) and last snapshot
                         from weak/ if that folder exists, else from DIR/wave-breakable/;
                         strong/, intermediate/, weak/breaks.csv counted if present
  wave-soft-stress,      as wave-soft, with boundary_force (N/m) in place of boundary_velocity
  wave-stiff-stress      (a stress step); the boundary speed is then the loaded row's plateau
  wave-soft-poly,        as wave-soft and wave-stiff, on the polydisperse deposit
  wave-stiff-poly
  wave-stiff, -stress,   also wave-dispersion.csv and .json if present (the stored study of
  -poly                  experiments/paper/studies/wave-dispersion, which make_report copies in)
wave-stiff is compared with DIR/wave-soft, wave-stiff-stress with DIR/wave-soft-stress and
wave-soft-stress with DIR/wave-soft; "stronger" is judged in stress and in velocity.
wave-soft-poly is compared with DIR/wave-soft (the equal-disk deposit), wave-stiff-poly with
DIR/wave-soft-poly as wave-stiff with wave-soft, and its stiff / soft speed ratio with that of
DIR/wave-stiff and DIR/wave-soft.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np

from . import common as c
from . import stats as st

ARRIVAL_LEVEL = 0.10  # the front arrives when |vy| first exceeds 10 % of the boundary speed
RISE_LEVEL = 0.90  # rise time: from arrival until |vy| first reaches 90 % of its peak (or cap)
SPEED_TOL = 0.30  # measured speed within 30 % of the expected one
STIFF_SPEED_MIN = 2.0  # "much" faster with 15 x stiffer bonds (sqrt(15) if the bonds carry all)
DIFFER_MIN = 0.10  # region-2 histories differ by more than 10 %
PAPER_REGIONS = (1, 2, 3, 6)  # the regions drawn in Figs. 15-16
STRENGTHS = ("strong", "intermediate", "weak")
STIFFNESS_RATIO = 15.0  # wave-stiff's bond modulus over wave-soft's
IMPEDANCE_TOL = 0.25  # a velocity or stress ratio within 25 % of the impedance ratio sqrt(15)
# stiff / soft front speed within 10 % of sqrt(15): the bonds alone carry a tensile front, so
# the stiff run is the soft one with time compressed by sqrt(15) (3.87 on the equal deposit)
SPEED_RATIO_TOL = 0.10


def _series(run_dir):
    return c.read_csv(Path(run_dir) / "series.csv", ("time",))


def region_columns(t):
    """{region number: column} of the vy_region_K columns present, by number."""
    cols = {}
    for name in t:
        if name.startswith("vy_region_") and name[len("vy_region_"):].isdigit():
            cols[int(name[len("vy_region_"):])] = name
    return dict(sorted(cols.items()))


def regions(summary):
    """{region number: (ymin, ymax, record)} from summary.json `regions`."""
    out = {}
    for r in summary.get("regions") or []:
        digits = "".join(ch for ch in str(r.get("name", "")) if ch.isdigit())
        if digits:
            lo, hi = r.get("ymin"), r.get("ymax")  # null: unbounded on that side
            out[int(digits)] = (float(lo) if lo is not None else -float("inf"),
                                float(hi) if hi is not None else float("inf"), r)
    return out


def boundary_speed(summary, t):
    """|boundary velocity| from summary.json, else the plateau of region 1 (median |vy| over
    the second half of the record)."""
    v = c.summary_value(summary, "boundary_velocity")
    if isinstance(v, (list, tuple)) and v:
        v = v[-1] if len(v) == 2 else math.hypot(*v)
    if c.finite(v) and v != 0:
        return abs(float(v)), "summary.json boundary_velocity"
    cols = region_columns(t)
    if 1 in cols and len(t["time"]) >= 2:
        a = np.abs(t[cols[1]][len(t["time"]) // 2:])
        if len(a) and np.median(a) > 0:
            return float(np.median(a)), "region-1 plateau"
    return None, "unknown"


def arrivals(t, vb):
    """{region: arrival time or None} at |vy| > 10 % of the boundary speed."""
    if not vb:
        return {k: None for k in region_columns(t)}
    return {k: c.first_crossing(t["time"], t[col], ARRIVAL_LEVEL * vb)
            for k, col in region_columns(t).items()}


def in_order(arr: dict) -> bool:
    """True if the front reaches the regions bottom to top: arrival times never decrease with
    the region number, and no region is reached while one below it is not."""
    times = [arr[k] for k in sorted(arr)]
    reached = [x is not None for x in times]
    if not all(reached[: sum(reached)]) or not any(reached):
        return False
    return c.is_increasing([x for x in times if x is not None], strict=False)


def rise_time(t, y, t_arrival):
    if t_arrival is None:
        return None
    a = np.abs(np.asarray(y, dtype=float))
    peak = float(np.max(a))
    hit = c.first_crossing(t["time"], a, RISE_LEVEL * peak * (1 - 1e-12))
    return None if hit is None else max(0.0, hit - t_arrival)


def incident_rise_time(t, y, t_arrival, vb):
    """The incident front's rise time, the one the report judges (docs/waves.md §4): rise_time on
    |y| capped at the boundary speed vb, i.e. from the front's arrival (10 % of vb) until |y| first
    reaches 90 % of the velocity step behind the front, whatever the reflections add later. None
    without an arrival or a boundary speed, or if |y| never reaches 90 % of vb in the record.
    For a stress step vb is wave_numbers' loaded-row velocity while the front rises. The
    wave-dispersion study (experiments/paper/studies/wave-dispersion) calls this function."""
    if t_arrival is None or not vb:
        return None
    a = np.abs(np.asarray(y, dtype=float))
    if not len(a) or float(np.max(a)) < RISE_LEVEL * vb:
        return None
    return rise_time(t, np.minimum(a, vb), t_arrival)


def _rising_row_velocity(t, arr):
    """Median |vy| of region 1 (the loaded row) over the second half of the front's rise to the
    top region, before any reflection gets back (m/s); None if the front did not get there."""
    cols = region_columns(t)
    top = max(cols) if cols else None
    t_top = arr.get(top) if top is not None else None
    if t_top is None or 1 not in cols:
        return None
    window = (t["time"] >= 0.5 * t_top) & (t["time"] <= t_top)
    return float(np.median(np.abs(t[cols[1]][window]))) if window.any() else None


def wave_numbers(run_dir):
    """Boundary speed, arrivals, fitted wave speed, peaks and rise times of a wave run: "rise",
    the whole-record rise time (to 90 % of the region's largest |vy| in the record, reflections
    included), and "incident_rise", the incident front's (incident_rise_time), which the
    report judges."""
    t = _series(run_dir)
    summary = c.read_summary(run_dir)
    vb, vb_source = boundary_speed(summary, t)
    arr = arrivals(t, vb)
    if vb_source == "region-1 plateau":
        # a stress step: the row's late plateau includes the reflections; once the arrivals are
        # known, its velocity before the first one comes back, and the arrivals again from that
        rising = _rising_row_velocity(t, arr)
        if rising:
            vb, vb_source = rising, "region-1 velocity while the front rises"
            arr = arrivals(t, vb)
    bands = regions(summary)
    cols = region_columns(t)
    pts = [(arr[k], 0.5 * (bands[k][0] + bands[k][1])) for k in arr if arr[k] is not None and k in bands]
    speed = c.slope([p[0] for p in pts], [p[1] for p in pts]) if len(pts) >= 2 else None
    return {
        "vb": vb, "vb_source": vb_source, "arrivals": arr, "speed": speed,
        "expected_speed": c.summary_value(summary, "expected_wave_speed"),
        "peak": {k: float(np.max(np.abs(t[col]))) for k, col in cols.items()},
        "rise": {k: rise_time(t, t[col], arr[k]) for k, col in cols.items()},
        "incident_rise": {k: incident_rise_time(t, t[col], arr[k], vb) for k, col in cols.items()},
        "top": max(cols) if cols else None,
    }


def _width(summary):
    """Width of the loaded row: region 1's extent along x (m)."""
    band = regions(summary).get(1)
    if band is None or band[2].get("xmin") is None or band[2].get("xmax") is None:
        return None
    return float(band[2]["xmax"]) - float(band[2]["xmin"])


def boundary_stress(run_dir, n=None):
    """Mean tensile stress the boundary row applies (Pa) until the front reaches the top
    region: a stress step's force over the width, or for a velocity step the boundary work
    over the row's displacement v t and the width (docs/waves.md §3)."""
    summary = c.read_summary(run_dir)
    width = _width(summary)
    if not width:
        return None
    force = c.summary_value(summary, "boundary_force")
    if isinstance(force, (list, tuple)) and len(force) == 2:
        return math.hypot(*force) / width
    n = n or wave_numbers(run_dir)
    t = _series(run_dir)
    t_top = n["arrivals"].get(n["top"]) if n["top"] is not None else None
    if t_top is None or not n["vb"] or "w_boundary" not in t:
        return None
    work = float(np.interp(t_top, t["time"], t["w_boundary"])) - float(t["w_boundary"][0])
    return work / (n["vb"] * t_top * width)


def loaded_row_velocity(run_dir, n=None):
    """Median |vy| of the loaded row while the front rises (m/s, _rising_row_velocity)."""
    n = n or wave_numbers(run_dir)
    return _rising_row_velocity(_series(run_dir), n["arrivals"])


# ------------------------------------------------------------------------- figures

def _draw_regions(ax, summary, snap):
    """The averaging regions as translucent bands over the assembly, numbered at the right."""
    xs = snap.x[:, 0] if len(snap.x) else np.array([0.0, 1.0])
    ys = snap.x[:, 1] if len(snap.x) else np.array([0.0, 1.0])
    for k, (ymin, ymax, rec) in regions(summary).items():
        ymin, ymax = max(ymin, float(ys.min())), min(ymax, float(ys.max()))
        # an unbounded side is written as null in summary.json: draw it to the deposit's edge
        xmin = float(rec["xmin"]) if rec.get("xmin") is not None else float(xs.min())
        xmax = float(rec["xmax"]) if rec.get("xmax") is not None else float(xs.max())
        color = f"C{k % 10}"
        ax.add_patch(c.plt.Rectangle((xmin, ymin), xmax - xmin, ymax - ymin, facecolor=color,
                                     alpha=0.22, edgecolor=color, lw=1.2, zorder=2.5))
        ax.text(xmax, 0.5 * (ymin + ymax), f" {k}", va="center", ha="left", fontsize=11,
                color=color, fontweight="bold")
    x0, x1 = ax.get_xlim()
    ax.set_xlim(x0, x1 + 0.08 * (x1 - x0))


def deposit_figure(run_dir, stem="fig14_deposit"):
    """Fig. 14: the deposit (first snapshot) with the averaging regions."""
    summary = c.read_summary(run_dir)
    first = c.snapshot(run_dir, 0)
    fig, axes = c.new_figure(size=(6.4, 6.8))
    ax = axes[0, 0]
    c.draw_assembly(ax, first, bond_color="0.35", bond_width=0.5,
                    title="deposit and the six averaging regions")
    _draw_regions(ax, summary, first)
    return c.save_figure(fig, run_dir, stem, svg=False)


def history_figure(run_dir, stem, reference_dir=None):
    """Velocity histories of regions 1, 2, 3, 6 stacked as in Figs. 15-16; the arrival of the
    front marked; optionally the same regions of a reference run in grey."""
    t = _series(run_dir)
    n = wave_numbers(run_dir)
    cols = region_columns(t)
    shown = [k for k in PAPER_REGIONS if k in cols] or list(cols)[:4]
    ref = None
    if reference_dir is not None and (Path(reference_dir) / "series.csv").is_file():
        ref = _series(reference_dir)
    fig, axes = c.new_figure(len(shown), 1, size=(6.8, 1.7 * len(shown) + 0.8), sharex=True, sharey=True)
    for ax, k in zip(axes[:, 0], reversed(shown)):  # top region on top, as in the deposit
        ax.plot(t["time"], t[cols[k]], color="tab:blue", lw=1.2, label=Path(run_dir).name)
        if ref is not None and cols[k] in ref:
            ax.plot(ref["time"], ref[cols[k]], color="0.6", lw=1, ls="--", label=Path(reference_dir).name)
        if n["arrivals"].get(k) is not None:
            ax.axvline(n["arrivals"][k], color="tab:red", lw=0.8, ls=":")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_ylabel(f"vy, region {k}")
    axes[0, 0].legend(fontsize=8, loc="upper right")
    axes[-1, 0].set_xlabel("time (s)")
    axes[0, 0].set_title("mean vertical velocity by region (dotted: arrival of the front)")
    return c.save_figure(fig, run_dir, stem)


def arrival_figure(run_dir):
    """Arrival time of the front against the height of each region's centre, with the fitted
    and the expected wave speed."""
    n = wave_numbers(run_dir)
    bands = regions(c.read_summary(run_dir))
    pts = sorted((n["arrivals"][k], 0.5 * (bands[k][0] + bands[k][1]), k)
                 for k in n["arrivals"] if n["arrivals"][k] is not None and k in bands)
    if not pts:
        raise c.ReportError("no arrival times (or no regions in summary.json) to plot")
    t, y, k = (np.array(v) for v in zip(*pts))
    fig, axes = c.new_figure(size=(5.4, 4.0))
    ax = axes[0, 0]
    ax.plot(t, y, "o", color="tab:blue", label="arrival (|vy| > 10 % of the boundary speed)")
    for ti, yi, ki in zip(t, y, k):
        ax.annotate(f" {ki}", (ti, yi), fontsize=8)
    if n["speed"] is not None:
        b = float(np.mean(y) - n["speed"] * np.mean(t))
        tt = np.array([0.0, float(t.max()) * 1.1])
        ax.plot(tt, b + n["speed"] * tt, color="tab:blue", lw=1, label=f"fit: {c.fmt(n['speed'])} m/s")
        if c.finite(n["expected_speed"]):
            ax.plot(tt, b + n["expected_speed"] * tt, color="tab:green", ls="--", lw=1,
                    label=f"expected: {c.fmt(n['expected_speed'])} m/s")
    ax.set_xlabel("arrival time (s)")
    ax.set_ylabel("height of the region's centre (m)")
    ax.set_title("arrival of the front by region")
    ax.legend(fontsize=8)
    return c.save_figure(fig, run_dir, "arrivals")


def wave_figures(run_dir, stem, reference=None):
    ref_dir = c.sibling(run_dir, reference) if reference else None
    return c.draw_all(run_dir, deposit_figure,
                      functools.partial(history_figure, stem=stem, reference_dir=ref_dir), arrival_figure)


def _breakable_table(run_dir):
    cols = tuple(f"vy_region_2_{s}" for s in STRENGTHS)
    return c.read_csv(Path(run_dir) / "series.csv", ("time",) + cols), cols


def weak_run_files(run_dir):
    """(breaks.csv, snapshot folder) of the weak-bond run: the weak/ sub-folder if the
    experiment wrote one, else the run folder itself."""
    run_dir = Path(run_dir)
    weak = run_dir / "weak"
    base = weak if (weak / "breaks.csv").is_file() or (weak / "snapshots").is_dir() else run_dir
    return base / "breaks.csv", base


BREAK_COLORS = {"tension": "tab:red", "shear": "tab:blue", "mixed": "tab:purple"}


def breakable_history_figure(run_dir):
    """Fig. 17: region 2 for the three strengths (and the unbreakable soft run, if any)."""
    t, cols = _breakable_table(run_dir)
    fig, axes = c.new_figure(size=(6.8, 4.2))
    ax = axes[0, 0]
    for s, col, color in zip(STRENGTHS, cols, ("tab:green", "tab:orange", "tab:red")):
        ax.plot(t["time"], t[col], color=color, lw=1.3, label=f"{s} bonds")
    soft = c.sibling(run_dir, "wave-soft") / "series.csv"
    if soft.is_file():
        ref = c.read_csv(soft)
        if "vy_region_2" in ref:
            ax.plot(ref["time"], ref["vy_region_2"], color="0.5", ls="--", lw=1, label="unbreakable (wave-soft)")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("vy, region 2 (m/s)")
    ax.set_title("region 2 for three bond strengths")
    ax.legend(fontsize=8)
    return c.save_figure(fig, run_dir, "fig17_breakable")


def broken_bonds_figure(run_dir):
    """The weak-bond run at its end: remaining bonds, and the broken ones at their midpoints."""
    breaks_path, base = weak_run_files(run_dir)
    files = c.snapshot_files(base)
    if not files and not breaks_path.is_file():
        raise c.ReportError("the weak-bond run left neither snapshots nor breaks.csv")
    fig, axes = c.new_figure(size=(6.4, 6.8))
    ax = axes[0, 0]
    snap = c.read_vtp(files[-1]) if files else None
    if snap is not None:
        c.draw_assembly(ax, snap, bond_color="0.6", bond_width=0.4)
    ax.set_title("weak bonds: broken bonds at the end")
    if breaks_path.is_file():
        b = c.read_csv(breaks_path, ("x", "y", "mode"))
        for mode in dict.fromkeys(b["mode"]):
            m = b["mode"] == mode
            ax.plot(b["x"][m], b["y"][m], "o", ms=3, color=BREAK_COLORS.get(mode, "k"),
                    label=f"{mode} ({int(m.sum())})", zorder=4)
        if len(b["mode"]):
            ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.06), ncol=3,
                      title="broken bonds (midpoints)")
    if snap is not None:
        _draw_regions(ax, c.read_summary(run_dir), snap)
    else:
        ax.set_aspect("equal")
    return c.save_figure(fig, run_dir, "broken_bonds_weak", svg=False)


def breakable_figures(run_dir):
    return c.draw_all(run_dir, breakable_history_figure, broken_bonds_figure)


# ------------------------------------------------------------------------- claims

def _speed_claims(n):
    out = [c.claim("arrival times, regions " + ", ".join(str(k) for k in n["arrivals"]),
                   ", ".join(c.fmt(v) for v in n["arrivals"].values()) + f" s (|vy| > 10 % of "
                   f"{c.fmt(n['vb'])} m/s, {n['vb_source']})",
                   "the front rises region by region", in_order(n["arrivals"]) if n["vb"] else None)]
    reached = sum(v is not None for v in n["arrivals"].values())
    out.append(c.claim("regions the front reaches in the record", f"{reached} of {len(n['arrivals'])}",
                       "all, up to region 6", reached == len(n["arrivals"]) if n["vb"] else None))
    exp = n["expected_speed"]
    r = c.ratio(n["speed"], exp) if c.finite(exp) else None
    out.append(c.claim("wave speed from the arrival times (m/s), fitted against region heights",
                       n["speed"], f"expected {c.fmt(exp)} m/s (± {SPEED_TOL:.0%})" if c.finite(exp)
                       else "summary.json gives no expected_wave_speed",
                       c.within(r, 1.0, SPEED_TOL)))
    top = n["top"]
    if top is not None and 2 in n["rise"]:
        ri = c.ratio(n["incident_rise"][top], n["incident_rise"][2])
        out.append(c.claim(f"rise time region {top} / region 2, {INCIDENT}", ri, DISPERSES, c.above(ri, 1.0)))
        rr = c.ratio(n["rise"][top], n["rise"][2])
        out.append(c.claim(f"rise time region {top} / region 2, {WHOLE_RECORD}", rr, DISPERSES, None))
    return out


# The stored study of the stiff runs' rise-time ratio (experiments/paper/studies/wave-dispersion,
# docs/waves.md §4), kept in the run folders of the stiff experiments (Experiment.stored). Its
# claims are shown beside the report's "rise time region 6 / region 2" (both measures), outside
# the verdict: the incident ratio over the study's seeds, and what the whole-record measure gives
# with the soft run's window in transit times and over the varied cases; they do not decide it.
DISPERSION_STUDY = "wave-dispersion.csv"
DISPERSION_FILES = (DISPERSION_STUDY, "wave-dispersion.json")
SHORT_WINDOW = "window 100/sqrt(15) us"  # the study's case of the soft run's window in transit times
DISPERSES = "> 1: the signal disperses as it rises"
# the two rise times of _speed_claims' ratio (docs/waves.md §4): the incident front's decides
INCIDENT = "incident front (10 → 90 % of the boundary speed)"
WHOLE_RECORD = ("whole record (to 90 % of the region's largest |vy|; outside the verdict: it includes "
                "the reflections, docs/waves.md §4)")
VARIED = ("damping", "disorder", "boundary", "width")  # the study's groups that vary one thing each


def dispersion_study_claims(run_dir):
    """The stored wave-dispersion study's numbers for this experiment (the rows of its case of
    the same name, over the study's seeds), if the run folder has it: the rise-time ratio of the
    incident front alone (to 90 % of the boundary speed; regions 6 / 2 and 5 / 2), the whole-record
    ratio on a record of 100/sqrt(15) us, and the largest of the whole-record ratio over the study's
    stiff cases with the shipped 100 us record (damping, disorder, boundary ramp, width), all
    outside the verdict."""
    path = Path(run_dir) / DISPERSION_STUDY
    if not path.is_file():
        return []
    t = c.read_csv(path, ("case", "seed", "report_ratio", "incident_ratio", "window_us"))
    name = Path(run_dir).name
    source = st.study_source(Path(run_dir) / DISPERSION_FILES[1], DISPERSION_STUDY)
    prefix = "wave-dispersion study (outside the verdict): "
    above = lambda lo, hi: st.decide_above(lo, hi, 1.0)  # noqa: E731
    specs = ((name, "incident_ratio", "incident front's rise time (10 → 90 % of the boundary speed), "
                                      "region 6 / region 2"),
             (name, "incident_5_2", "incident front's rise time, region 5 / region 2 (region 6 touches "
                                    "the free top)"),
             (f"{name}, {SHORT_WINDOW}", "report_ratio", "the whole-record rise time region 6 / region 2 on a "
                                                         "record of 100/√15 µs (the soft run's 100 µs in the "
                                                         "front's transit times)"))
    out = []
    for case, column, quantity in specs:
        rows = t["case"] == case
        if column in t and rows.any():
            out += st.study_claims({column: np.asarray(t[column], dtype=float)[rows]},
                                   [(column, quantity, DISPERSES, above)], source, prefix, counted=False)
    varied = np.isin(t["group"], VARIED) if "group" in t else np.full(len(t["case"]), False)
    stiff = [cs for cs in dict.fromkeys(t["case"][varied]) if str(cs).startswith("wave-stiff")]
    means = {cs: float(np.nanmean(np.asarray(t["report_ratio"], dtype=float)[t["case"] == cs])) for cs in stiff
             if np.all(np.abs(np.asarray(t["window_us"], dtype=float)[t["case"] == cs] - 100.0) < 2.0)}
    if means:
        best = max(means, key=means.get)
        out.append(c.claim(f"{prefix}the whole-record rise time region 6 / region 2 with the 100 µs record, largest "
                           f"mean over the study's {len(means)} stiff cases (damping, disorder, boundary ramp, "
                           f"width; {source})", f"{c.fmt(means[best])} ({best})", DISPERSES, None,
                           short=f"{prefix}largest whole-record ratio over {len(means)} stiff cases, 100 µs record"))
    return out


def soft_claims(run_dir):
    return _speed_claims(wave_numbers(run_dir))


def _against(run_dir, other):
    """This run's numbers and speed claims, the folder of the run `other` beside it and its
    numbers (None, with a claim that says so, if it was not run)."""
    n = wave_numbers(run_dir)
    out = _speed_claims(n)
    other_dir = c.sibling(run_dir, other)
    if not (other_dir / "series.csv").is_file():
        out.append(c.claim(f"comparison with {other}", None, f"{other} not run", None))
        return n, out, other_dir, None
    return n, out, other_dir, wave_numbers(other_dir)


def stiff_claims(run_dir, soft="wave-soft"):
    """The run against the soft-bond run `soft` beside it on the same deposit."""
    n, out, soft_dir, s = _against(run_dir, soft)
    out += dispersion_study_claims(run_dir)
    if s is None:
        return out
    speed = c.ratio(n["speed"], s["speed"])
    out.append(c.claim("wave speed stiff / soft", speed,
                       f"much faster (> {STIFF_SPEED_MIN:g}; √15 = {math.sqrt(15):.2f} if the bonds "
                       "carry all the stiffness)", c.above(speed, STIFF_SPEED_MIN)))
    top = n["top"]
    if top is not None and top in s["peak"]:
        out.append(c.claim(f"peak |vy| in region {top}, stiff / soft", c.ratio(n["peak"][top], s["peak"][top]),
                           "> 1: a stronger wave", c.above(c.ratio(n["peak"][top], s["peak"][top]), 1.0)))
        ri = c.ratio(n["incident_rise"].get(top), s["incident_rise"].get(top))
        out.append(c.claim(f"rise time in region {top}, stiff / soft, {INCIDENT}", ri, "< 1: a sharper wave",
                           c.below(ri, 1.0)))
        rr = c.ratio(n["rise"].get(top), s["rise"].get(top))
        out.append(c.claim(f"rise time in region {top}, stiff / soft, {WHOLE_RECORD}", rr, "< 1: a sharper wave",
                           None))
    stress = c.ratio(boundary_stress(run_dir, n), boundary_stress(soft_dir, s))
    out.append(c.claim("mean boundary stress while the front rises, stiff / soft (velocity step)", stress,
                       f"> 1: a stronger wave in stress (√15 = {math.sqrt(STIFFNESS_RATIO):.2f}: the same "
                       "velocity through a √15 higher impedance)", c.above(stress, 1.0)))
    return out


def soft_stress_claims(run_dir):
    """The stress step of wave-soft's own mean stress gives wave-soft's velocity."""
    n, out, soft_dir, s = _against(run_dir, "wave-soft")
    if s is None:
        return out
    sigma, sigma_v = boundary_stress(run_dir, n), boundary_stress(soft_dir, s)
    out.append(c.claim("stress step (this run) / wave-soft's mean boundary stress", c.ratio(sigma, sigma_v),
                       "1: the step is the velocity run's stress", None))
    r = c.ratio(loaded_row_velocity(run_dir, n), s["vb"])
    out.append(c.claim("loaded row's |vy| under the stress step / wave-soft's boundary speed", r,
                       f"1 (± {IMPEDANCE_TOL:.0%}): stress = impedance x velocity either way",
                       c.within(r, 1.0, IMPEDANCE_TOL)))
    return out


def stiff_stress_claims(run_dir):
    """The same stress through the stiffer deposit: a faster front, a smaller velocity."""
    n, out, soft_dir, s = _against(run_dir, "wave-soft-stress")
    out += dispersion_study_claims(run_dir)
    if s is None:
        return out
    speed = c.ratio(n["speed"], s["speed"])
    out.append(c.claim("wave speed stiff / soft, stress step", speed,
                       f"much faster (> {STIFF_SPEED_MIN:g})", c.above(speed, STIFF_SPEED_MIN)))
    r = c.ratio(loaded_row_velocity(run_dir, n), loaded_row_velocity(soft_dir, s))
    expected = 1.0 / math.sqrt(STIFFNESS_RATIO)
    out.append(c.claim("loaded row's |vy|, stiff / soft, the same stress step", r,
                       f"1/√15 = {expected:.2f} (± {IMPEDANCE_TOL:.0%}): under a stress step the stiffer "
                       "deposit's wave is weaker in velocity; the paper's 'much stronger' holds in stress "
                       "under a velocity step (wave-stiff)", c.within(r, expected, IMPEDANCE_TOL)))
    return out


def _speed_ratio(run_dir, stiff, soft):
    """Front speed of the run `stiff` over that of `soft`, both beside run_dir (None if either
    was not run)."""
    dirs = [c.sibling(run_dir, name) for name in (stiff, soft)]
    if not all((d / "series.csv").is_file() for d in dirs):
        return None
    return c.ratio(*(wave_numbers(d)["speed"] for d in dirs))


def soft_poly_claims(run_dir):
    """The soft wave through the polydisperse deposit against the equal-disk one."""
    n, out, _, e = _against(run_dir, "wave-soft")
    if e is None:
        return out
    out.append(c.claim("wave speed, polydisperse / equal-disk deposit (soft bonds)", c.ratio(n["speed"], e["speed"]),
                       "not in the paper (one deposit); affine estimates: "
                       f"{c.fmt(c.ratio(n['expected_speed'], e['expected_speed']))}", None))
    top = n["top"]
    if top is not None and top in e["peak"]:
        out.append(c.claim(f"peak |vy| in region {top}, polydisperse / equal-disk deposit",
                           c.ratio(n["peak"][top], e["peak"][top]), "not in the paper", None))
    return out


def stiff_poly_claims(run_dir):
    """wave-stiff's claims on the polydisperse deposit, and its speed ratio against the equal
    deposit's."""
    out = stiff_claims(run_dir, soft="wave-soft-poly")
    poly = _speed_ratio(run_dir, Path(run_dir).name, "wave-soft-poly")
    if poly is None:
        return out
    equal = _speed_ratio(run_dir, "wave-stiff", "wave-soft")
    root = math.sqrt(STIFFNESS_RATIO)
    out.append(c.claim("wave speed stiff / soft: polydisperse; equal-disk deposit",
                       f"{c.fmt(poly)}; {c.fmt(equal) if equal is not None else 'wave-stiff, wave-soft not run'}",
                       f"√15 = {root:.2f} (± {SPEED_RATIO_TOL:.0%}) on either deposit: the bonds alone carry "
                       "the tensile front", c.within(poly, root, SPEED_RATIO_TOL)))
    return out


def breakable_numbers(run_dir):
    t, cols = _breakable_table(run_dir)
    time = t["time"]
    peak = {s: float(np.max(np.abs(t[col]))) if len(time) else None for s, col in zip(STRENGTHS, cols)}
    integral = {s: float(np.trapz(np.abs(t[col]), time)) if len(time) >= 2 else None
                for s, col in zip(STRENGTHS, cols)}
    return peak, integral


def breakable_claims(run_dir):
    peak, integral = breakable_numbers(run_dir)
    dp = c.relative_difference(peak["strong"], peak["weak"])
    di = c.relative_difference(integral["strong"], integral["weak"])
    diffs = [d for d in (dp, di) if d is not None]
    out = [c.claim("strong vs weak, region 2: relative difference of peak |vy|; of ∫|vy| dt",
                   f"{c.fmt(dp)}; {c.fmt(di)}", f"the histories differ (> {DIFFER_MIN:.0%})",
                   max(diffs) > DIFFER_MIN if diffs else None),
           c.claim("peak |vy| in region 2: strong, intermediate, weak",
                   ", ".join(c.fmt(peak[s]) for s in STRENGTHS) + " m/s", "no figure given", None)]
    paths = [Path(run_dir) / s / "breaks.csv" for s in STRENGTHS]
    counts = [c.n_rows(c.read_csv(p)) if p.is_file() else None for p in paths]
    if any(n is not None for n in counts):
        out.append(c.claim("broken bonds: strong, intermediate, weak", ", ".join(c.fmt(n) for n in counts),
                           "no figure given", None))
    return out


ARRIVALS_CAPTION = ("Arrival time of the front against the height of each region (numbered), "
                    "the fitted wave speed and the one expected from the stiffnesses.")

EXPERIMENTS = [
    c.Experiment(
        "wave-soft", "Figs. 14–15", "A stress wave through a bonded deposit, soft bonds",
        "Disks are let settle under gravity one on top of the other; the deposit is bonded with "
        "unbreakable bonds and divided into six horizontal averaging regions (Fig. 14). From time zero "
        "the lowermost boundary disks are pulled down at a constant speed, sending a tensile step up "
        "through the deposit. The mean vertical velocity in regions 1, 2, 3 and 6 (Fig. 15) shows the "
        "step arriving later, and increasingly smeared out, the higher the region: it disperses.",
        lambda d: wave_figures(d, "fig15_histories"), soft_claims,
        {"fig14_deposit": "Our Fig. 14: the deposit (bonds as grey lines) with the six regions.",
         "fig15_histories": "Our Fig. 15: mean vertical velocity in regions 1, 2, 3 and 6.",
         "arrivals": ARRIVALS_CAPTION}),
    c.Experiment(
        "wave-stiff", "Fig. 16", "The same wave with 15 times stiffer bonds",
        "The same test with the bond modulus raised fifteen-fold. The paper's Fig. 16 shows a much "
        "stronger and sharper wave than Fig. 15.",
        lambda d: wave_figures(d, "fig16_histories", reference="wave-soft"), stiff_claims,
        {"fig14_deposit": "The deposit of this run with its six regions.",
         "fig16_histories": "Our Fig. 16: mean vertical velocity in regions 1, 2, 3 and 6; dashed, the "
                            "soft-bond run.",
         "arrivals": ARRIVALS_CAPTION}, stored=DISPERSION_FILES),
    c.Experiment(
        "wave-soft-stress", "not in the paper (Figs. 14–15 by a stress step)", "The wave of wave-soft launched by a stress step",
        "Not in the paper: the boundary row of wave-soft pulled by a constant force (the mean stress "
        "with which it pulls at 1 m/s in wave-soft) instead of moved at a constant velocity, to tell "
        "what 'stronger' means when the stiffness changes.",
        lambda d: wave_figures(d, "stress_histories", reference="wave-soft"), soft_stress_claims,
        {"fig14_deposit": "The deposit of this run with its six regions.",
         "stress_histories": "Mean vertical velocity in regions 1, 2, 3 and 6 under the stress step; "
                             "dashed, wave-soft (the velocity step).",
         "arrivals": ARRIVALS_CAPTION}),
    c.Experiment(
        "wave-stiff-stress", "not in the paper (Fig. 16 by a stress step)", "The stress step through 15 times stiffer bonds",
        "Not in the paper: the stress step of wave-soft-stress through the deposit of wave-stiff. The "
        "same stress moves the particles of the stiffer deposit √15 times less.",
        lambda d: wave_figures(d, "stress_histories", reference="wave-soft-stress"), stiff_stress_claims,
        {"fig14_deposit": "The deposit of this run with its six regions.",
         "stress_histories": "Mean vertical velocity in regions 1, 2, 3 and 6 under the stress step; "
                             "dashed, the soft-bond run under the same step.",
         "arrivals": ARRIVALS_CAPTION}, stored=DISPERSION_FILES),
    c.Experiment(
        "wave-soft-poly", "not in the paper (Figs. 14–15 on a second deposit)",
        "The soft wave through a polydisperse deposit",
        "Not in the paper: wave-soft on a second sample, a gravity deposit of disks with radii "
        "uniform in 0.8–1.2 mm instead of equal disks, to tell what in the wave belongs to the "
        "packing. The paper's deposit is of one size.",
        lambda d: wave_figures(d, "poly_histories", reference="wave-soft"), soft_poly_claims,
        {"fig14_deposit": "The polydisperse deposit with its six regions.",
         "poly_histories": "Mean vertical velocity in regions 1, 2, 3 and 6; dashed, wave-soft (the "
                           "equal-disk deposit).",
         "arrivals": ARRIVALS_CAPTION}),
    c.Experiment(
        "wave-stiff-poly", "not in the paper (Fig. 16 on a second deposit)",
        "15 times stiffer bonds in the polydisperse deposit",
        "Not in the paper: wave-stiff on the polydisperse deposit of wave-soft-poly. The paper's "
        "claim of Fig. 16, a much stronger and sharper wave with stiffer bonds, checked on a "
        "second sample.",
        lambda d: wave_figures(d, "poly_histories", reference="wave-soft-poly"), stiff_poly_claims,
        {"fig14_deposit": "The polydisperse deposit with its six regions.",
         "poly_histories": "Mean vertical velocity in regions 1, 2, 3 and 6; dashed, the soft-bond "
                           "run on the same deposit.",
         "arrivals": ARRIVALS_CAPTION}, stored=DISPERSION_FILES),
    c.Experiment(
        "wave-breakable", "Fig. 17", "The wave with breakable bonds of three strengths",
        "The same loading with bonds that may break, at three strengths: strong, intermediate and weak. "
        "The region-2 velocity histories (Fig. 17) differ markedly: the strength of the bonds, not "
        "only their stiffness, governs the signal that passes through the medium.",
        breakable_figures, breakable_claims,
        {"fig17_breakable": "Our Fig. 17: mean vertical velocity in region 2 for the three strengths.",
         "broken_bonds_weak": "The weak-bond run at its end: remaining bonds in grey, broken bonds "
                              "marked at their midpoints by mode."}),
]

figures, claims, verdict = c.module_api(EXPERIMENTS)
