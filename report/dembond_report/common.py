"""Shared pieces of the report: reading run folders, small numerics, drawing, verdicts.

Everything an experiment module needs that is not specific to one experiment lives here,
so that the modules only say what to plot and which numbers decide the paper's claim.
"""

from __future__ import annotations

import csv
import functools
import json
import math
import traceback
import xml.etree.ElementTree as ET
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from . import vtk  # noqa: E402

plt.rcParams.update({
    "figure.dpi": 100,
    "savefig.dpi": 120,
    "font.size": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "svg.fonttype": "none",
    "svg.hashsalt": "dembond",  # reproducible SVG ids
})

# Verdict words (the page shows NOT as "not reproduced").
REPRODUCED, PARTLY, NOT, UNDECIDED, FAILED, NOT_RUN = (
    "reproduced", "partly", "not", "undecided", "failed", "not run")


class ReportError(Exception):
    """A run folder lacks something the report needs (a file, a column, a field)."""


class PartialFigures(Exception):
    """Some figures of a run were drawn and some failed: `paths` and `errors` say which."""

    def __init__(self, paths, errors):
        super().__init__("; ".join(errors))
        self.paths, self.errors = paths, errors


# --------------------------------------------------------------------------------------
# Experiments and their claims
# --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Experiment:
    """One experiment of the paper: how to draw it and which numbers decide its claim."""

    name: str
    figure: str  # the paper's figure(s), e.g. "Fig. 4"
    title: str
    paper: str  # what the paper reports, in our words
    figures: Callable[[Path], list]
    claims: Callable[[Path], list]
    captions: dict = field(default_factory=dict)  # figure file stem -> caption
    tables: tuple = ()  # optional CSV files of the run folder shown as tables
    # measured studies kept in experiments/paper/results/ (too long for `dembond paper`),
    # copied into the run folder when it has none, so that the tables and claims can use them
    stored: tuple = ()


def claim(quantity: str, ours, paper, holds, *, short: str | None = None, undecided: bool = False) -> dict:
    """One row of a deciding-numbers table. `holds` is True, False or None (no decision).
    short: the quantity without where its numbers come from, for the verdict's reason (default:
    the quantity); undecided: a claim the verdict counts that its numbers leave undecided (a
    study's interval across the limit), which the reason names, unlike a number shown for
    information."""
    return {"quantity": quantity, "ours": ours, "paper": paper,
            "holds": None if holds is None else bool(holds),
            "short": quantity if short is None else short, "undecided": holds is None and bool(undecided)}


def judge(claims: Iterable[dict]) -> str:
    """Verdict from the claims: every decided claim holds, some hold, none holds."""
    decided = [c["holds"] for c in claims if c["holds"] is not None]
    if not decided:
        return UNDECIDED
    if all(decided):
        return REPRODUCED
    if not any(decided):
        return NOT
    return PARTLY


def reason(claims: Sequence[dict]) -> str:
    """The verdict's reason in one line, from the claims judge() reads: how many decided claims
    hold, each that fails with our number against the paper's, and those left undecided that
    the verdict counts (named when one or two); and, where some of this run's claims were set
    aside for a study's (their `rests_on`, shear.rest_on_study), on what the verdict rests."""
    decided = [cl for cl in claims if cl["holds"] is not None]
    fails = [cl for cl in decided if not cl["holds"]]
    pending = [cl for cl in claims if cl.get("undecided")]
    if not decided:
        text = "no number decides a claim"
    elif not fails:
        text = {1: "the one decided claim holds", 2: "both decided claims hold"}.get(
            len(decided), f"all {len(decided)} decided claims hold")
    else:
        text = f"{len(decided) - len(fails)} of {len(decided)} decided claims hold; fails: " + "; ".join(
            f"{cl.get('short', cl['quantity'])}: ours {fmt(cl['ours'])}, paper: {fmt(cl['paper'])}" for cl in fails)
    rests = [cl["rests_on"] for cl in claims if cl.get("rests_on")]
    for where in dict.fromkeys(rests):
        k = rests.count(where)
        text += f"; {k} of this run's claims rest on {where}" if k > 1 else f"; one of this run's claims rests on {where}"
    if pending:
        text += "; undecided at this n: " + ("; ".join(cl.get("short", cl["quantity"]) for cl in pending)
                                             if len(pending) <= 2 else f"{len(pending)} claims")
    return text


def find_experiment(experiments: Sequence[Experiment], name: str) -> Experiment | None:
    """The experiment called `name`, or else the one whose name is the longest prefix of it
    followed by '-' (so `compaction-halfrate` is drawn as a compaction run)."""
    for exp in experiments:
        if exp.name == name:
            return exp
    best = None
    for exp in experiments:
        if name.startswith(exp.name + "-") and (best is None or len(exp.name) > len(best.name)):
            best = exp
    return best


def module_api(experiments: Sequence[Experiment], default: Experiment | None = None):
    """The `figures(run_dir)`, `claims(run_dir)` and `verdict(run_dir)` functions of an
    experiment module, dispatching on the run folder's name (to `default` if none matches)."""

    def spec(run_dir) -> Experiment:
        name = Path(run_dir).name
        exp = find_experiment(experiments, name) or default
        if exp is None:
            raise ReportError(f"no experiment of this module is called {name!r}")
        return exp

    def figures(run_dir) -> list:
        return spec(run_dir).figures(Path(run_dir))

    def claims(run_dir) -> list:
        return spec(run_dir).claims(Path(run_dir))

    def verdict(run_dir) -> str:
        return judge(claims(run_dir))

    return figures, claims, verdict


# --------------------------------------------------------------------------------------
# Reading run folders
# --------------------------------------------------------------------------------------

def _to_float(text: str) -> float:
    text = text.strip()
    return math.nan if text == "" else float(text)


@functools.lru_cache(maxsize=64)
def _read_csv_cached(path: str, mtime: float) -> dict:
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise ReportError(f"{path} is empty") from None
        rows = [r for r in reader if r]
    columns = {}
    for k, name in enumerate(header):
        values = [r[k] if k < len(r) else "" for r in rows]
        try:
            columns[name] = np.array([_to_float(v) for v in values], dtype=float)
        except ValueError:
            columns[name] = np.array([v.strip() for v in values], dtype=object)
        columns[name].setflags(write=False)
    return columns


def read_csv(path, required: Iterable[str] = ()) -> dict:
    """A CSV file as {column: array}; numeric columns as floats, others as strings.
    Raises ReportError if the file or one of the `required` columns is missing."""
    path = Path(path)
    if not path.is_file():
        raise ReportError(f"missing file {path.parent.name}/{path.name}")
    table = _read_csv_cached(str(path), path.stat().st_mtime)
    missing = [c for c in required if c not in table]
    if missing:
        raise ReportError(f"{path.parent.name}/{path.name} lacks column(s) {', '.join(missing)}")
    return table


def read_summary(run_dir) -> dict:
    path = Path(run_dir) / "summary.json"
    if not path.is_file():
        raise ReportError(f"missing file {Path(run_dir).name}/summary.json")
    with open(path) as fh:
        return json.load(fh)


def summary_value(summary: dict, key: str, default=None):
    """A field of summary.json, looked up at the top level and then under `parameters`."""
    if key in summary and summary[key] is not None:
        return summary[key]
    params = summary.get("parameters") or {}
    return params.get(key, default)


def n_rows(table: dict) -> int:
    return len(next(iter(table.values()))) if table else 0


def rows_where(table: dict, column: str, value) -> np.ndarray:
    """Boolean mask of the rows whose `column` equals `value` (all rows if no such column)."""
    if column not in table:
        return np.ones(n_rows(table), dtype=bool)
    return np.asarray(table[column] == value, dtype=bool)


def sibling(run_dir, name: str) -> Path:
    return Path(run_dir).parent / name


# --------------------------------------------------------------------------------------
# Snapshots (.vtp, VTK XML PolyData, ASCII or binary)
# --------------------------------------------------------------------------------------

@dataclass
class Snapshot:
    x: np.ndarray  # (N, 2) disk centres
    radius: np.ndarray  # (N,)
    cluster: np.ndarray  # (N,) int, -1 outside clusters
    velocity: np.ndarray  # (N, 2)
    bonds: np.ndarray  # (M, 2) disk indices of intact bonds
    intact_fraction: np.ndarray  # (M,)
    time: float = 0.0
    cell_h: np.ndarray | None = None  # 2x2, columns are the cell vectors
    periodic: tuple = (False, False)

    def bond_vectors(self) -> np.ndarray:
        """Vector from disk i to disk j of each bond, minimum image in periodic directions."""
        if len(self.bonds) == 0:
            return np.zeros((0, 2))
        d = self.x[self.bonds[:, 1]] - self.x[self.bonds[:, 0]]
        return minimum_image(d, self.cell_h, self.periodic)


def minimum_image(d: np.ndarray, h: np.ndarray | None, periodic) -> np.ndarray:
    """Shortest periodic images of the branch vectors `d` (rows) in the cell `h`."""
    if h is None or not any(periodic):
        return d
    s = d @ np.linalg.inv(h).T  # fractional coordinates
    for k in range(2):
        if periodic[k]:
            s[:, k] -= np.round(s[:, k])
    return s @ np.asarray(h).T


def read_vtp(path) -> Snapshot:
    """Parse one snapshot (the disks' frame_NNNNN.vtp and its bonds_NNNNN.vtp) written as in
    docs/output-format.md, ASCII or binary. Frames of older runs, with the bonds as lines of the
    frame itself, are read too."""
    path = Path(path)
    if not path.is_file():
        raise ReportError(f"missing snapshot {path.name}")
    bonds_path = vtk.companion(path, "bonds")
    stamp = bonds_path.stat().st_mtime if bonds_path.is_file() else 0.0
    return _read_vtp_cached(str(path), path.stat().st_mtime, stamp)


@functools.lru_cache(maxsize=8)
def _read_vtp_cached(path_text: str, mtime: float, bonds_mtime: float) -> Snapshot:
    path = Path(path_text)
    try:
        frame = vtk.VtkFile(path)
        x = frame.points()[:, :2]
        n = len(x)
        pdata = frame.arrays("PointData")

        def point(name, comps=1, default=0.0):
            if name not in pdata:
                return np.full((n, comps) if comps > 1 else n, default, dtype=float)
            return frame.named("PointData", name, comps).astype(float)

        bonds, intact = np.zeros((0, 2), dtype=int), np.zeros(0)
        nverts = int(frame.piece().get("NumberOfVerts", 0))
        if frame.lines():  # an older frame: the bonds are its lines, joining the disks' points
            bonds = np.array([[c[0], c[-1]] for c in frame.lines()], dtype=int).reshape(-1, 2)
            cdata = frame.arrays("CellData")
            intact = (frame.values(cdata["intact_fraction"])[nverts:nverts + len(bonds)] if "intact_fraction" in cdata
                      else np.ones(len(bonds)))
        elif vtk.companion(path, "bonds").is_file():
            # one cell per bond, two for a bond drawn by halves across a periodic boundary
            b = vtk.VtkFile(vtk.companion(path, "bonds"))
            first = np.unique(b.named("CellData", "bond"), return_index=True)[1] if b.lines() else np.zeros(0, int)
            bonds = np.stack([b.named("CellData", "i")[first], b.named("CellData", "j")[first]], axis=1).astype(int) \
                if len(first) else bonds
            intact = b.named("CellData", "intact_fraction")[first].astype(float) if len(first) else intact
        fields = frame.arrays("FieldData")
        cell_h = frame.values(fields["cell_h"]).astype(float).reshape(2, 2) if "cell_h" in fields else None
        periodic = tuple(bool(v) for v in frame.values(fields["periodic"])) if "periodic" in fields else (False, False)
        time = float(frame.values(fields["TimeValue"])[0]) if "TimeValue" in fields else 0.0
    except (vtk.VtkError, OSError, KeyError, ValueError, zlib.error) as exc:
        raise ReportError(f"cannot read snapshot {path.name}: {exc}") from None
    return Snapshot(
        x=x.astype(float), radius=point("radius"), cluster=point("cluster", default=-1).astype(int),
        velocity=point("velocity", 3)[:, :2], bonds=bonds, intact_fraction=intact,
        time=time, cell_h=cell_h, periodic=periodic)


def snapshot_files(run_dir) -> list:
    """The disks' snapshot files of a run in time order (part 0 of snapshots.pvd, else by name)."""
    run_dir = Path(run_dir)
    pvd = run_dir / "snapshots.pvd"
    if pvd.is_file():
        try:
            files = [run_dir / ds.get("file") for ds in ET.parse(pvd).getroot().iter("DataSet")
                     if ds.get("part", "0") == "0"]
            files = [f for f in files if f.is_file()]
            if files:
                return files
        except ET.ParseError:
            pass
    return sorted((run_dir / "snapshots").glob("frame_*.vtp"))


def snapshot(run_dir, which: int) -> Snapshot:
    """Snapshot number `which` of a run in time order (0 the first, -1 the last)."""
    files = snapshot_files(run_dir)
    if not files:
        raise ReportError(f"{Path(run_dir).name} has no snapshots")
    return read_vtp(files[which])


# --------------------------------------------------------------------------------------
# Small numerics
# --------------------------------------------------------------------------------------

def finite(x) -> bool:
    return x is not None and isinstance(x, (int, float, np.floating, np.integer)) and math.isfinite(x)


def ratio(a, b):
    """a / b, or None when either is missing or b is zero."""
    if not (finite(a) and finite(b)) or b == 0:
        return None
    return float(a) / float(b)


def above(x, limit):
    """x > limit, None when x is unknown (so the claim stays undecided)."""
    return None if not finite(x) else x > limit


def below(x, limit):
    return None if not finite(x) else x < limit


def within(x, target, tol):
    return None if not finite(x) else abs(x - target) <= tol


def is_increasing(values: Sequence[float], strict: bool = True) -> bool:
    """True if the finite sequence rises at every step (or never falls, if not strict)."""
    v = np.asarray(values, dtype=float)
    if len(v) < 2 or not np.all(np.isfinite(v)):
        return False
    d = np.diff(v)
    return bool(np.all(d > 0) if strict else np.all(d >= 0))


def slope(x, y):
    """Least-squares slope of y against x, None with fewer than two distinct x."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if len(x) < 2 or np.ptp(x) == 0:
        return None
    return float(np.polyfit(x, y, 1)[0])


def running_mean(y, window: int) -> np.ndarray:
    """Centred running mean, the window shrinking at the ends (same length as y)."""
    y = np.asarray(y, dtype=float)
    if window <= 1 or len(y) < 3:
        return y.copy()
    window = min(window, len(y))
    c = np.concatenate([[0.0], np.cumsum(y)])
    half = window // 2
    idx = np.arange(len(y))
    lo = np.clip(idx - half, 0, len(y))
    hi = np.clip(idx + half + 1, 0, len(y))
    return (c[hi] - c[lo]) / (hi - lo)


def first_crossing(t, y, level: float):
    """First t at which |y| exceeds `level` (linear interpolation), None if never."""
    t = np.asarray(t, dtype=float)
    a = np.abs(np.asarray(y, dtype=float))
    above = np.nonzero(a > level)[0]
    if len(above) == 0:
        return None
    k = int(above[0])
    if k == 0:
        return float(t[0])
    f = (level - a[k - 1]) / (a[k] - a[k - 1])
    return float(t[k - 1] + f * (t[k] - t[k - 1]))


def relative_difference(a, b):
    """|a - b| / max(|a|, |b|), 0 when both are zero."""
    if not (finite(a) and finite(b)):
        return None
    m = max(abs(a), abs(b))
    return 0.0 if m == 0 else abs(a - b) / m


# --------------------------------------------------------------------------------------
# Drawing
# --------------------------------------------------------------------------------------

def draw_all(run_dir, *makers) -> list:
    """Call each figure maker with the run folder (each returns a path or a list of paths); one
    that fails does not stop the others. Raises PartialFigures with the drawn paths if any
    failed."""
    paths, errors = [], []
    for make in makers:
        try:
            out = make(Path(run_dir))
        except Exception as exc:  # reported in the page, the other figures still drawn
            errors.append(str(exc) if isinstance(exc, ReportError) else
                          f"{type(exc).__name__}: {exc}\n{traceback.format_exc(limit=4)}")
            continue
        paths += out if isinstance(out, list) else [out]
    if errors:
        raise PartialFigures(paths, errors)
    return paths


def new_figure(nrows=1, ncols=1, size=(6.4, 4.4), **kw):
    fig, axes = plt.subplots(nrows, ncols, figsize=size, squeeze=False, **kw)
    return fig, axes


def save_figure(fig, run_dir, stem: str, svg: bool = True) -> Path:
    """Save `fig` as STEM.png (and STEM.svg) in the run folder; returns the PNG path."""
    run_dir = Path(run_dir)
    fig.tight_layout()
    png = run_dir / f"{stem}.png"
    fig.savefig(png, metadata={"Software": None})
    if svg:
        fig.savefig(run_dir / f"{stem}.svg", metadata={"Date": None})
    plt.close(fig)
    return png


def _cell_origin(snap: Snapshot):
    """Where the periodic cell starts: (0, 0) if the centres lie in [0, 1) fractional
    coordinates, -h(1/2, 1/2) if they lie in [-1/2, 1/2); None if neither fits."""
    if snap.cell_h is None or len(snap.x) == 0:
        return None
    s = snap.x @ np.linalg.inv(snap.cell_h).T
    tol = 0.02
    if s.min() >= -tol and s.max() <= 1 + tol:
        return np.zeros(2)
    if s.min() >= -0.5 - tol and s.max() <= 0.5 + tol:
        return -0.5 * (snap.cell_h[:, 0] + snap.cell_h[:, 1])
    return None


def draw_assembly(ax, snap: Snapshot, *, bond_length="full", bond_color="tab:red",
                  disk_colors=None, label_clusters=False, bond_width=1.4,
                  disk_face="#e8e8e8", disk_edge="#555555", title=None):
    """Disks as circles and intact bonds as lines between centres (minimum image).

    bond_length: "full" draws each bond centre to centre; "intact" draws it with a length
    proportional to its intact fraction, centred on the bond's midpoint (the paper's Fig. 7).
    disk_colors: optional per-disk face colours. label_clusters writes each disk's cluster
    number (>= 0) inside it (the paper's Fig. 9)."""
    faces = disk_colors if disk_colors is not None else [disk_face] * len(snap.x)
    circles = [Circle((x, y), r) for (x, y), r in zip(snap.x, snap.radius)]
    ax.add_collection(PatchCollection(circles, facecolors=faces, edgecolors=disk_edge,
                                      linewidths=0.4, zorder=1))
    r_pt = _mean_radius_points(ax, snap)
    if len(snap.bonds):
        d = snap.bond_vectors()
        mid = snap.x[snap.bonds[:, 0]] + 0.5 * d
        scale = np.clip(snap.intact_fraction, 0, 1)[:, None] if bond_length == "intact" else 1.0
        half = 0.5 * d * scale
        segs = np.stack([mid - half, mid + half], axis=1)
        # a bond across a periodic boundary is drawn at both of its disks
        raw = snap.x[snap.bonds[:, 1]] - snap.x[snap.bonds[:, 0]]
        wrapped = np.any(np.abs(raw - d) > 1e-9 * (1 + np.abs(raw)), axis=1)
        if wrapped.any():
            mid_j = snap.x[snap.bonds[wrapped, 1]] - 0.5 * d[wrapped]
            segs = np.concatenate([segs, np.stack([mid_j - half[wrapped], mid_j + half[wrapped]], axis=1)])
        ax.add_collection(LineCollection(segs, colors=bond_color, linewidths=min(bond_width, max(0.3, 0.35 * r_pt)),
                                         zorder=2, capstyle="butt"))
    if label_clusters and len(snap.x):
        fs = float(np.clip(0.9 * r_pt, 2.5, 9))
        for (x, y), c in zip(snap.x, snap.cluster):
            if c >= 0:
                ax.text(x, y, str(c), ha="center", va="center", fontsize=fs, zorder=3)
    origin = _cell_origin(snap)
    if origin is not None:
        a, b = snap.cell_h[:, 0], snap.cell_h[:, 1]
        corners = np.array([origin, origin + a, origin + a + b, origin + b, origin])
        ax.plot(corners[:, 0], corners[:, 1], color="0.3", lw=0.8, ls="--", zorder=0)
    set_assembly_limits(ax, snap)
    if title:
        ax.set_title(title)


def _mean_radius_points(ax, snap: Snapshot) -> float:
    """About how many points a mean disk radius spans in the drawn figure."""
    if not len(snap.x):
        return 1.0
    r = float(np.mean(snap.radius))
    span = max(np.ptp(snap.x[:, 0]), np.ptp(snap.x[:, 1])) + 4 * r
    width_pt = 0.8 * min(ax.figure.get_size_inches()) * 72
    return r * width_pt / max(span, 1e-30)


def set_assembly_limits(ax, snap: Snapshot):
    ax.set_aspect("equal")
    ax.grid(False)
    if len(snap.x):
        r = float(np.max(snap.radius)) if len(snap.radius) else 0.0
        ax.set_xlim(snap.x[:, 0].min() - 2 * r, snap.x[:, 0].max() + 2 * r)
        ax.set_ylim(snap.x[:, 1].min() - 2 * r, snap.x[:, 1].max() + 2 * r)


def cluster_colors(cluster: np.ndarray) -> list:
    """A pale colour per cluster (white for disks in no cluster)."""
    palette = plt.get_cmap("tab20").colors
    return [(1, 1, 1) if c < 0 else tuple(0.55 + 0.45 * np.array(palette[c % 20]))
            for c in cluster]


def fmt(value) -> str:
    """A number as text with 3 significant digits; other values as they are."""
    if value is None:
        return "–"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(value):
            return "–"
        if value == 0:
            return "0"
        if 100 <= abs(value) < 1e5:
            return f"{value:.0f}"
        return f"{value:.3g}"
    return str(value)

