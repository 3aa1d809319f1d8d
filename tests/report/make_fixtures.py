#!/usr/bin/python3
"""Small synthetic run folders, shaped like the output of `dembond paper`, for the report test.

    /usr/bin/python3 tests/report/make_fixtures.py DIR [SOURCE_DIR]

The curves are made up (analytic or hand-shaped) but follow the contract of
docs/output-format.md and the column lists of the experiment issues. They are built so that
most experiments reproduce the paper, bond-stiffness only partly (as eq. 1 does), one run
failed (shear-nc-unbonded), one is not run (shear-oc-unbonded), one record stops before the
front reaches the top (wave-soft-short, status "interrupted": claims left undecided rather than
NaN), and one folder
is no experiment of the paper (custom-run, a single output row).
"""

from __future__ import annotations

import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

INTERRUPTED_ERROR = "interrupted by the user (SIGINT) at step 2400"
FAILED_ERROR = "servo did not converge: p = 3.2e5 Pa after 200000 steps (target 1e5 Pa)"


# ------------------------------------------------------------------------- writers

def write_csv(path: Path, header, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            w.writerow([f"{v:.10g}" if isinstance(v, float) else v for v in r])


def write_columns(path: Path, cols: dict):
    names = list(cols)
    n = len(cols[names[0]])
    write_csv(path, names, ([cols[k][i] if isinstance(cols[k][i], str) else float(cols[k][i])
                             for k in names] for i in range(n)))


def write_summary(run: Path, name: str, status="ok", error=None, **extra):
    run.mkdir(parents=True, exist_ok=True)
    data = {"name": name, "scenario": f"experiments/paper/{name}.toml", "status": status,
            "error": error, "parameters": {}, "disks": extra.pop("disks", 2),
            "bonds_initial": extra.pop("bonds_initial", 1), "steps": 1000,
            "simulated_time": 1e-3, "wall_seconds": 0.5,
            "stages": extra.pop("stages", [{"name": "run", "steps": 1000, "time": 1e-3,
                                            "end_reason": "done"}]),
            "final": {}}
    data.update(extra)
    (run / "summary.json").write_text(json.dumps(data, indent=1))


def _data_array(name, values, comps=1, kind="Float64"):
    text = " ".join(f"{v:.9g}" for v in np.ravel(values))
    return (f'<DataArray type="{kind}" Name="{name}" NumberOfComponents="{comps}" format="ascii">'
            f"{text}</DataArray>\n")


def write_vtp(path: Path, x, r, bonds, intact, cluster, time=0.0, cell_h=None, periodic=(0, 0)):
    """A snapshot as docs/output-format.md describes it."""
    n, m = len(x), len(bonds)
    pts = np.column_stack([x, np.zeros(n)])
    vel = np.zeros((n, 3))
    beta = 1 - np.asarray(intact, dtype=float)
    h = np.eye(2) if cell_h is None else cell_h
    conn_l = np.ravel(bonds).astype(int) if m else np.zeros(0, int)
    cells = lambda a, b: np.concatenate([a, b])  # noqa: E731  vertices first, then lines
    xml = ['<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">\n',
           "<PolyData>\n<FieldData>\n",
           _data_array("TimeValue", [time]).replace('NumberOfComponents="1"', 'NumberOfTuples="1"'),
           _data_array("cell_h", [h[0, 0], h[0, 1], h[1, 0], h[1, 1]]).replace(
               'NumberOfComponents="1"', 'NumberOfTuples="4"'),
           _data_array("periodic", periodic, kind="Int32").replace('NumberOfComponents="1"', 'NumberOfTuples="2"'),
           _data_array("step", [0], kind="Int64").replace('NumberOfComponents="1"', 'NumberOfTuples="1"'),
           "</FieldData>\n",
           f'<Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="{m}" NumberOfStrips="0" '
           'NumberOfPolys="0">\n',
           "<PointData>\n", _data_array("radius", r), _data_array("velocity", vel, 3),
           _data_array("omega", np.zeros(n)), _data_array("cluster", cluster, kind="Int32"),
           _data_array("id", np.arange(n), kind="Int64"), "</PointData>\n",
           "<CellData>\n",
           _data_array("kind", cells(np.zeros(n), np.ones(m)), kind="Int32"),
           _data_array("beta_over_alpha", cells(np.zeros(n), beta)),
           _data_array("intact_fraction", cells(np.zeros(n), intact)),
           _data_array("fn", cells(np.zeros(n), np.zeros(m))),
           "</CellData>\n",
           "<Points>\n", _data_array("Points", pts, 3), "</Points>\n",
           "<Verts>\n", _data_array("connectivity", np.arange(n), kind="Int64"),
           _data_array("offsets", np.arange(1, n + 1), kind="Int64"), "</Verts>\n",
           "<Lines>\n", _data_array("connectivity", conn_l, kind="Int64"),
           _data_array("offsets", 2 * np.arange(1, m + 1), kind="Int64"), "</Lines>\n",
           "</Piece>\n</PolyData>\n</VTKFile>\n"]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(xml))


def write_pvd(run: Path, frames):
    items = "".join(f'<DataSet timestep="{t:.9g}" part="0" file="snapshots/{f}"/>\n' for t, f in frames)
    (run / "snapshots.pvd").write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                                       f"<Collection>\n{items}</Collection>\n</VTKFile>\n")


# ------------------------------------------------------------------------- geometry

def random_disks(n, size, radius, rng, periodic=True):
    """Random sequential addition of equal disks in a square of side `size`."""
    x = []
    while len(x) < n:
        p = rng.uniform(0, size, 2)
        ok = True
        for q in x:
            d = p - q
            if periodic:
                d -= size * np.round(d / size)
            if d @ d < (2 * radius) ** 2:
                ok = False
                break
        if ok:
            x.append(p)
    return np.array(x)


def close_pairs(x, radius, size, gap, periodic=True):
    pairs = []
    for i in range(len(x)):
        for j in range(i + 1, len(x)):
            d = x[j] - x[i]
            if periodic:
                d -= size * np.round(d / size)
            if np.linalg.norm(d) - 2 * radius < gap:
                pairs.append((i, j))
    return np.array(pairs, dtype=int).reshape(-1, 2)


def clusters_of(n, bonds):
    parent = list(range(n))

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for i, j in bonds:
        parent[find(i)] = find(j)
    roots = [find(i) for i in range(n)]
    sizes = {r: roots.count(r) for r in set(roots)}
    ids, out = {}, []
    for r in roots:
        if sizes[r] < 2:
            out.append(-1)
        else:
            out.append(ids.setdefault(r, len(ids)))
    return np.array(out)


# ------------------------------------------------------------------------- experiments

def eq1(alpha, beta, delta):
    a = 1 + delta
    f = lambda w: -w + a / math.sqrt(a * a - 1) * math.acos((a * math.cos(w) - 1) / (a - math.cos(w)))  # noqa: E731
    return f(math.asin(alpha)) - f(math.asin(beta))


def bond_stiffness(root):
    run = root / "bond-stiffness"
    rows = []
    for delta in (0.01, 0.05, 0.1, 0.25, 0.5):
        for r in np.linspace(0, 0.98, 50):
            rows.append([0.5, delta, float(r), eq1(0.5, 0.5 * r, delta) / eq1(0.5, 0, delta), 1 - float(r)])
    write_csv(run / "series.csv", ["alpha", "delta", "beta_over_alpha", "k_rel", "k_rel_linear"], rows)
    write_summary(run, "bond-stiffness")


def bond_rate(root):
    run = root / "bond-rate"
    k, f_qs, rows = 1e7, 100.0, []
    for lam in (0.01, 0.1, 0.5, 2.0):
        peak = f_qs * (1 + lam)
        u_peak = peak / k
        for u in np.linspace(0, 2.5 * u_peak, 80):
            f = k * u if u <= u_peak else max(0.0, peak * (1 - (u - u_peak) / (1.2 * u_peak)))
            rows.append([lam, float(u), float(f)])
    write_csv(run / "series.csv", ["lambda", "displacement", "force"], rows)
    write_summary(run, "bond-rate", quasi_static_peak_force=f_qs)


def bond_cycle(root):
    run = root / "bond-cycle"
    k0, b0, rows = 1e7, 0.2, []
    b = b0
    for u in np.linspace(0, 1e-5, 60):  # load: the crack grows past 5e-6
        if u > 5e-6:
            b = b0 + 0.3 * (u - 5e-6) / 5e-6
        rows.append(["load", float(u), k0 * (1 - b) * u, b])
    for u in np.linspace(1e-5, -5e-6, 60)[1:]:  # unload along the secant, stiff in compression
        rows.append(["unload", float(u), k0 * (1 - b) * u if u > 0 else k0 * u, b])
    b_prev = b
    for u in np.linspace(-5e-6, 1.3e-5, 70)[1:]:  # reload, growth only past the old peak
        if u > 1e-5:
            b = b_prev + 0.1 * (u - 1e-5) / 3e-6
        rows.append(["reload", float(u), k0 * (1 - b) * u if u > 0 else k0 * u, b])
    write_csv(run / "series.csv", ["phase", "displacement", "force", "beta_over_alpha"], rows)
    write_summary(run, "bond-cycle")


def compaction_curve(ev_max, n, noise, rng):
    ev = np.linspace(0, ev_max, n)
    p = 4e6 * ev / (1 + 40 * ev) + 5e8 * np.maximum(ev - 0.7 * ev_max, 0) ** 2 + noise * rng.normal(size=n)
    p = np.maximum(p, 0)
    share = np.clip(1 - ev / (0.35 * ev_max), 0.05, 1)
    return ev, p, share


def compaction(root, rng):
    run = root / "compaction"
    size, radius = 10.0, 0.5
    x = random_disks(60, size, radius, rng)
    bonds = close_pairs(x, radius, size, 0.5 * radius)
    intact = rng.uniform(0.1, 0.8, len(bonds))
    h = size * np.eye(2)
    write_vtp(run / "snapshots/frame_00000.vtp", x, np.full(len(x), radius), bonds, intact,
              clusters_of(len(x), bonds), cell_h=h, periodic=(1, 1))
    keep = bonds[rng.uniform(size=len(bonds)) < 0.5]
    xf = x * 0.9  # compacted cell
    write_vtp(run / "snapshots/frame_00200.vtp", xf, np.full(len(x), radius), keep,
              np.full(len(keep), 0.3), clusters_of(len(x), keep), time=1.0, cell_h=0.9 * h, periodic=(1, 1))
    write_pvd(run, [(0.0, "frame_00000.vtp"), (1.0, "frame_00200.vtp")])
    for folder, noise in ((run, 2e3), (run / "halfrate", 1e3)):
        ev, p, share = compaction_curve(0.2, 120, noise, np.random.default_rng(7))
        ev_un = np.linspace(0.2, 0.185, 20)[1:]
        p_un = p[-1] * (ev_un - 0.185) / 0.015
        n_c, n_u = len(ev), len(ev_un)
        broken = np.concatenate([np.round(np.linspace(0, 0.5 * len(bonds), n_c)), np.full(n_u, round(0.5 * len(bonds)))])
        write_columns(folder / "series.csv", {
            "step": np.arange(n_c + n_u), "stage": ["compact"] * n_c + ["unload"] * n_u,
            "ev": np.concatenate([ev, ev_un]), "p": np.concatenate([p, p_un]),
            "p_contact": np.concatenate([p * (1 - share), p_un * 0.95]),
            "p_bond": np.concatenate([p * share, p_un * 0.05]),
            "bonds_intact": len(bonds) - broken, "bonds_broken": broken,
            "clusters": np.concatenate([np.linspace(8, 14, n_c).round(), np.full(n_u, 14)])})
    write_summary(run, "compaction", disks=len(x), bonds_initial=len(bonds),
                  stages=[{"name": "compact", "steps": 12000, "time": 1.0, "end_reason": "strain reached"},
                          {"name": "unload", "steps": 2000, "time": 0.1, "end_reason": "pressure reached"}])


def shear_series(oc: bool, rng, peak=1.3, n=200):
    """compact (and unload) then shear at p = 1e5: NC rises to 4e4, OC peaks and softens."""
    stage, ev, p, tau, gamma = [], [], [], [], []
    top = 3e5 if oc else 1e5
    for s in np.linspace(0, 1, 60):
        stage.append("compact"), ev.append(0.06 * s * (top / 1e5) ** 0.3), p.append(top * s)
        tau.append(0.0), gamma.append(0.0)
    if oc:
        for s in np.linspace(0, 1, 30)[1:]:
            stage.append("unload"), ev.append(ev[-1] - 0.0004), p.append(top - (top - 1e5) * s)
            tau.append(0.0), gamma.append(0.0)
    ev0 = ev[-1]
    res = 4e4
    for g in np.linspace(0, 0.2, n):
        if oc:
            t = res * (1 + (peak - 1) * (g / 0.03) * math.exp(1 - g / 0.03))
            e = ev0 - 0.01 * (1 - math.exp(-g / 0.05))
        else:
            t = res * (1 - math.exp(-g / 0.025))
            e = ev0 + 0.008 * (1 - math.exp(-g / 0.05))
        stage.append("shear"), ev.append(e), p.append(1e5 * (1 + 0.005 * rng.normal()))
        tau.append(t * (1 + 0.01 * rng.normal())), gamma.append(float(g))
    return {"stage": stage, "ev": ev, "p": p, "tau": tau, "gamma": gamma}


def shear(root, rng):
    for name, oc in (("shear-nc", False), ("shear-oc", True)):
        run = root / name
        write_columns(run / "series.csv", shear_series(oc, rng))
        n = 12 if oc else 18
        size = rng.integers(2, 9 if oc else 7, n)
        rg = 0.5 * np.sqrt(size) * (0.8 if oc else 1.0) * rng.uniform(0.9, 1.1, n)
        write_columns(run / "clusters_before_shear.csv", {"cluster": np.arange(n), "size": size,
                                                          "gyration_radius": rg})
        write_summary(run, name, disks=244, bonds_initial=300,
                      stages=[{"name": s, "steps": 5000, "time": 0.5, "end_reason": "done"}
                              for s in (("compact", "unload", "shear") if oc else ("compact", "shear"))])
    write_summary(root / "shear-nc-unbonded", "shear-nc-unbonded", status="failed", error=FAILED_ERROR)


def deposit(run, rng, n_cols=14, n_rows=18, radius=0.5):
    x = []
    for row in range(n_rows):
        for col in range(n_cols):
            x.append([(col + 0.5 * (row % 2)) * 2 * radius + rng.uniform(-0.05, 0.05),
                      row * math.sqrt(3) * radius + radius + rng.uniform(-0.05, 0.05)])
    x = np.array(x)
    bonds = close_pairs(x, radius, 0, 0.3 * radius, periodic=False)
    write_vtp(run / "snapshots/frame_00000.vtp", x, np.full(len(x), radius), bonds,
              np.ones(len(bonds)), clusters_of(len(x), bonds))
    write_vtp(run / "snapshots/frame_00100.vtp", x, np.full(len(x), radius), bonds,
              np.ones(len(bonds)), clusters_of(len(x), bonds), time=0.05)
    write_pvd(run, [(0.0, "frame_00000.vtp"), (0.05, "frame_00100.vtp")])
    height = float(x[:, 1].max() + radius)
    bands = [{"name": f"region_{k + 1}", "xmin": 0.0, "xmax": float(x[:, 0].max() + radius),
              "ymin": height * k / 6, "ymax": height * (k + 1) / 6} for k in range(6)]
    return bands, x, len(bonds)


def wave_series(bands, speed, spread, gain, t_end, n=400):
    t = np.linspace(0, t_end, n)
    cols = {"time": t}
    for k, b in enumerate(bands, start=1):
        y = 0.5 * (b["ymin"] + b["ymax"])
        t0, w = y / speed, spread * (0.2 + y)
        amp = -0.1 * (1 + (gain - 1) * min(1.0, k / 3))
        cols[f"vy_region_{k}"] = amp * 0.5 * (1 + np.tanh((t - t0) / w))
    return cols


def waves(root, rng):
    for name, speed, spread, gain, t_end in (("wave-soft", 500.0, 2e-4, 1.0, 0.06),
                                             ("wave-stiff", 1800.0, 0.5e-4, 1.3, 0.06),
                                             ("wave-soft-poly", 450.0, 2e-4, 1.0, 0.06),
                                             ("wave-stiff-poly", 1750.0, 0.5e-4, 1.3, 0.06),
                                             ("wave-soft-short", 500.0, 2e-4, 1.0, 0.012)):
        run = root / name
        bands, x, m = deposit(run, rng)
        write_columns(run / "series.csv", wave_series(bands, speed, spread, gain, t_end))
        short = name.endswith("-short")
        write_summary(run, name, disks=len(x), bonds_initial=m, regions=bands, boundary_velocity=-0.1,
                      expected_wave_speed=0.9 * speed, status="interrupted" if short else "ok",
                      error=INTERRUPTED_ERROR if short else None)
    run = root / "wave-breakable"
    bands, x, m = deposit(run / "weak", rng)
    t = np.linspace(0, 0.03, 300)
    base = -0.1 * 0.5 * (1 + np.tanh((t - 0.005) / 1e-3))
    write_columns(run / "series.csv", {"time": t, "vy_region_2_strong": base,
                                       "vy_region_2_intermediate": base * (1 - 0.3 * (t > 0.01)),
                                       "vy_region_2_weak": base * np.exp(-np.maximum(t - 0.006, 0) / 0.004)})
    broken = [(float(x[i, 0]), float(x[i, 1])) for i in range(0, 3 * 14)]
    modes = ("tension", "shear", "mixed")
    for strength, count in (("strong", 0), ("intermediate", 12), ("weak", len(broken))):
        write_csv(run / strength / "breaks.csv", ["step", "time", "i", "j", "x", "y", "mode"],
                  [[k, 0.004 + 1e-4 * k, k, k + 1, bx, by, modes[k % 3]]
                   for k, (bx, by) in enumerate(broken[:count])])
    write_summary(run, "wave-breakable", disks=len(x), bonds_initial=m, regions=bands, boundary_velocity=-0.1)


def custom(root):
    run = root / "custom-run"
    write_csv(run / "series.csv", ["step", "time", "p", "ev"], [[0, 0.0, 0.0, 0.0]])
    write_csv(run / "breaks.csv", ["step", "time", "i", "j", "x", "y", "mode"], [])
    write_summary(run, "custom-run", scenario="somewhere/else.toml")


# Five seeds at 244 disks and two at 2000 (as experiments/paper/results/seeds.csv): the report
# must judge each size on its own, by the interval of its mean.
SEED_STUDY = {"seed": np.array([1, 2, 3, 4, 5, 1, 2]), "disks": np.array([244.0] * 5 + [2000.0] * 2),
              "peak_over_residual": np.array([1.22, 1.31, 1.18, 1.27, 1.24, 1.60, 1.64])}


def write_scenarios(source: Path, names):
    """Stand-ins for experiments/paper/NAME.toml under a source folder."""
    folder = source / "experiments" / "paper"
    folder.mkdir(parents=True, exist_ok=True)
    for name in names:
        (folder / f"{name}.toml").write_text(f'# fixture scenario\nname = "{name}"\n')


def write_fixtures(root, source=None) -> list:
    """Write all fixture run folders under `root` (and, if `source` is given, their scenario
    files under source/experiments/paper/); returns the run folders' names."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(12345)
    bond_stiffness(root)
    bond_rate(root)
    bond_cycle(root)
    compaction(root, rng)
    shear(root, rng)
    waves(root, rng)
    custom(root)
    names = sorted(d.name for d in root.iterdir() if (d / "summary.json").is_file())
    # the stored seed and size study: where the report finds it (source/experiments/paper/
    # results/, copied into shear-oc), or straight in the run folder without a source
    write_columns((Path(source) / "experiments" / "paper" / "results" if source is not None else root / "shear-oc")
                  / "seeds.csv", SEED_STUDY)
    if source is not None:
        write_scenarios(Path(source), names)
    return names


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    print("\n".join(write_fixtures(sys.argv[1], sys.argv[2] if len(sys.argv) == 3 else None)))
