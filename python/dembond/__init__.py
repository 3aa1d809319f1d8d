"""dembond from Python: a TOML scenario's run driven step by step (docs/python.md).

    import dembond
    sim = dembond.Simulation(dembond.load("tests/data/two_stage.toml"), out="out/two-stage")
    sim.run()                      # every stage: the same files as `dembond run`

The stage loop, its outputs and checkpoints are the CLI's (include/dembond/run.hpp,
ScenarioRun); this package adds the Pythonic surface.
"""
import atexit
import builtins
import collections
import json
import math
import operator
import os
import shutil
import signal
import tempfile
import threading
import tomllib
import weakref

import numpy as np

from . import _dembond
from ._dembond import Scenario, ScenarioError

__version__ = _dembond.__version__  # the project's version (CMakeLists.txt)
__all__ = ["load", "load_sweep", "SweepCase", "Simulation", "Runner", "Scenario", "ScenarioError", "read_series",
           "read_run", "__version__"]


def _toml_value(value, key):
    """A Python value as the TOML text of a --set line for `key`: bool, int, float, str, a list
    or tuple of values, a dict of values (a TOML table, which replaces the key's table whole);
    numpy's scalars and arrays as the Python values they hold."""
    if isinstance(value, np.generic):
        value = value.item()
    elif isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"set: {key}: {value!r} is not a finite number")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v, f"{key}[{k}]") for k, v in enumerate(value)) + "]"
    if isinstance(value, dict):
        for name in value:
            if not isinstance(name, str):
                raise TypeError(f"set: {key}: the table's key {name!r} is not a str")
        return "{" + ", ".join(f"{_toml_key(name)} = {_toml_value(v, f'{key}.{name}')}" for name, v in value.items()) + "}"
    raise TypeError(f"set: {key}: {value!r} ({type(value).__name__}) is not a TOML value "
                    f"(bool, int, float, str, a list of values or a dict of them)")


def _toml_key(name):
    """A table's key: bare where TOML allows it (letters, digits, '_', '-'), else quoted."""
    return name if name and all(c.isascii() and (c.isalnum() or c in "_-") for c in name) else json.dumps(name)


def _set_lines(set):
    """{"key.path": value} as the CLI's --set lines."""
    return [] if set is None else [f"{key}={_toml_value(value, key)}" for key, value in dict(set).items()]


def _toml_document(path):
    """The file's TOML as a dict, or None where it cannot be read or parsed (the scenario
    reader then says why, by file and line)."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except (OSError, ValueError):
        return None


def load(path, set=None):
    """Reads and checks a scenario, with `set` = {"key.path": value} applied like the CLI's
    --set key.path=value (a value may be a dict: a TOML table, which replaces the key's table
    whole, e.g. set={"stage.load.until": {"quantity": "gamma", "above": 0.01}}). Raises
    ScenarioError (with .file, .line, .key) as `dembond check` reports it. A scenario with
    [experiment] kind = "sweep" loads as the sweep (which Simulation does not run); a
    `dembond sweep` file whose [sweep] table names another scenario is a ValueError (it is no
    scenario itself); load_sweep opens the cases of either."""
    path = os.fspath(path)
    doc = _toml_document(path)
    if doc is not None and isinstance(doc.get("sweep"), dict) and "scenario" in doc["sweep"]:
        raise ValueError(f"{path}: a `dembond sweep` file, whose [sweep] scenario is another file: "
                         f"dembond.load_sweep({path!r}) opens its cases")
    return _dembond._load(path, _set_lines(set))


class SweepCase(collections.namedtuple("SweepCase", "label values scenario")):
    """One case of a sweep: `label` (the name of its folder under the sweep's, as the CLI
    names it), `values` ({key: value} of what the case sets) and `scenario` (a Scenario of
    one run, for Simulation)."""


def _set_values(lines):
    """--set lines "key=TOML" as {key: Python value}."""
    values = {}
    for line in lines:
        key, _, text = line.partition("=")
        values[key] = tomllib.loads("v = " + text)["v"]
    return values


def load_sweep(path, set=None):
    """The cases of a sweep, each a SweepCase(label, values, scenario) to run as a Simulation:
    a `dembond sweep` file (its [sweep] table: every combination of the keys' values, the last
    key varying fastest, as `dembond sweep` runs them) or a scenario with [experiment] kind =
    "sweep" (its values in order, as `dembond run` runs them). `set` is applied to every case
    as in load(); a key that the sweep itself sets is a ValueError. Another scenario is a
    ValueError (open it with load)."""
    path = os.fspath(path)
    sets = _set_lines(set)
    doc = _toml_document(path)
    if doc is not None and isinstance(doc.get("sweep"), dict):
        scenario, keys, cases = _dembond._sweep_file(path)
        _refuse_swept(path, set, keys)
        return [SweepCase(folder, _set_values(overrides), _dembond._load(scenario, overrides + sets))
                for folder, _, overrides in cases]
    base = _dembond._load(path, sets)
    if base.kind != "sweep":
        raise ValueError(f"{path}: not a sweep (a [sweep] table, or [experiment] kind = \"sweep\") but a {base.kind}: "
                         f"open it with dembond.load")
    cases = _dembond._experiment_sweep_cases(base)
    _refuse_swept(path, set, _set_values(cases[0][2][len(sets):]) if cases else [])
    return [SweepCase(label, _set_values(overrides[len(sets):]), scenario) for label, _, overrides, scenario in cases]


def _refuse_swept(path, set, keys):
    """A `set` key that the sweep sets itself would make every case the same run."""
    swept = sorted(builtins.set(keys) & builtins.set(dict(set or {})))
    if swept:
        raise ValueError(f"load_sweep: set: {', '.join(swept)}: swept by {path} itself (every case would be one run)")


def _columns(header, rows):
    """CSV rows as a dict of numpy columns: numbers as float (int where every value is one),
    other columns as str; a pandas DataFrame when pandas is installed."""
    table = {}
    for k, name in enumerate(header):
        values = [r[k] for r in rows]
        try:
            column = np.array([float(v) for v in values])
            if column.size and np.all(np.isfinite(column)) and np.all(column == np.round(column)) and \
                    all("." not in v and "e" not in v.lower() for v in values):
                column = column.astype(np.int64)
        except ValueError:
            column = np.array(values, dtype=str)
        table[name] = column
    try:
        import pandas
    except ImportError:
        return table
    return pandas.DataFrame(table)


def read_series(path):
    """A series.csv (or any of a run's CSV files) as a dict of numpy columns, or a pandas
    DataFrame when pandas is installed. Lines starting with '#' are notes."""
    with open(path, newline="") as f:
        lines = [line.rstrip("\n") for line in f if line.strip() and not line.startswith("#")]
    if not lines:
        raise ValueError(f"{path}: no header line")
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:]]
    for n, r in enumerate(rows, start=2):
        if len(r) != len(header):
            raise ValueError(f"{path}: row {n} has {len(r)} fields, the header {len(header)}")
    return _columns(header, rows)


def read_run(folder):
    """A run folder read back: {"summary": dict, "series": columns, "breaks": columns,
    "final_packing": columns, "properties": dict or None} (docs/output-format.md)."""
    folder = os.fspath(folder)
    with open(os.path.join(folder, "summary.json")) as f:
        run = {"summary": json.load(f)}
    for name in ("series", "breaks", "final_packing"):
        path = os.path.join(folder, name + ".csv")
        run[name] = read_series(path) if os.path.exists(path) else None
    path = os.path.join(folder, "properties.json")
    run["properties"] = json.load(open(path)) if os.path.exists(path) else None
    return run


def _delegated(name, doc, writable=False):
    """A Simulation property that is the compiled run's (python/module.cpp)."""
    def get(self):
        return getattr(self._run, name)

    def put(self, value):
        setattr(self._run, name, value)
    return property(get, put if writable else None, doc=doc)


_open_folders = {}  # realpath of a run folder -> weak reference to its Simulation


def _on_stop_signal(signum, frame):
    """SIGINT, SIGTERM and SIGHUP in a process that drives a Simulation: as `dembond run`
    stops on each (docs/python.md, "Ctrl-C"). KeyboardInterrupt is raised where Python is:
    inside a step the run ends "interrupted" with its files complete (the module's loop sees
    it); elsewhere every open run is marked, and is finished "interrupted" when it is collected
    or the process exits (without a handler SIGTERM killed the process and left summary.json at
    "running")."""
    for ref in list(_open_folders.values()):
        sim = ref()
        if sim is not None and not sim._run.done:
            sim._stopped_by = signal.Signals(signum).name
    raise KeyboardInterrupt(signal.Signals(signum).name)


def _install_stop_handlers():
    """Takes SIGINT, SIGTERM and SIGHUP where Python's own default is in place (a handler of
    the script's own is left alone); signal handlers can only be set from the main thread."""
    if threading.current_thread() is not threading.main_thread():
        return
    for sig, default in ((signal.SIGINT, signal.default_int_handler), (signal.SIGTERM, signal.SIG_DFL),
                         (signal.SIGHUP, signal.SIG_DFL)):
        if signal.getsignal(sig) is default:
            signal.signal(sig, _on_stop_signal)


def _end_stopped_runs():
    """At exit: the runs a signal stopped outside a step end "interrupted", not "ok"."""
    for ref in list(_open_folders.values()):
        sim = ref()
        if sim is not None:
            sim._end_if_stopped()


atexit.register(_end_stopped_runs)


class Simulation:
    """A run of a scenario into the folder `out` (None: a new temporary folder), stepped from
    Python. Stages end and begin as in `dembond run`; once the last stage has ended the run is
    finished (summary.json, final_packing.csv written)."""

    def __init__(self, scenario, out=None, threads=1, _resume=False):
        if isinstance(scenario, (str, os.PathLike)):
            scenario = load(scenario)
        if not isinstance(scenario, Scenario):
            raise TypeError(f"Simulation: expected a dembond.Scenario or a path, got {type(scenario).__name__}")
        if out is None:
            out = tempfile.mkdtemp(prefix=f"dembond-{scenario.name}-")
        self.scenario = scenario
        self.out = os.fspath(out)
        # the folder's lock (src/run/stage/output_dir.cpp) is counted within a process: a second open
        # Simulation of this process into the same folder is refused here
        key = os.path.realpath(self.out)
        other = _open_folders.get(key)
        if other is not None and other() is not None and not other()._run.done:
            raise RuntimeError(f"the output folder {self.out} is in use by another dembond run "
                               f"(a Simulation of this process): finish it, or give another folder")
        self._stopped_by = None  # the signal that stopped the run outside a step (_on_stop_signal)
        _install_stop_handlers()
        self._run = _dembond._Run(scenario, self.out, int(threads), _resume)
        # held while a thread steps the run (_one_driver); re-entrant: a run() callback may step
        self._driving = threading.RLock()
        self._runners = []  # every(): the functions called every n steps, in the order attached
        _open_folders[key] = weakref.ref(self)

    @classmethod
    def restore(cls, path, threads=1):
        """Continues the run whose folder (or its checkpoint.bin) is `path` from its latest
        checkpoint, as `dembond run FILE --resume DIR` does: the scenario and its --set lines
        are those its summary.json names. Controls changed by a script are not part of a
        checkpoint: the stage's own apply again."""
        folder = os.fspath(path)
        if os.path.basename(folder) == "checkpoint.bin":
            folder = os.path.dirname(folder) or "."
        if not os.path.exists(os.path.join(folder, "checkpoint.bin")):
            raise FileNotFoundError(f"{folder}: no checkpoint.bin to restore")
        with open(os.path.join(folder, "summary.json")) as f:
            summary = json.load(f)
        sets = summary["parameters"].get("overrides", [])
        scenario = _dembond._load(summary["scenario"], sets)
        return cls(scenario, out=folder, threads=threads, _resume=True)

    # -- running -------------------------------------------------------------------------
    def _one_driver(self, what):
        """The run is stepped with the GIL released: two threads stepping it at once lost steps
        and left a summary "ok" with no stages. A second driver is refused, not queued."""
        if not self._driving.acquire(blocking=False):
            raise RuntimeError(f"{what}: the run is being stepped by another thread; drive a Simulation from one "
                               f"thread at a time")
        return _Release(self._driving)

    def step(self, n=1):
        """Up to n steps (across stage ends); returns the steps taken (fewer once done)."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise TypeError(f"step: n must be an int, got {type(n).__name__}")
        with self._one_driver("step"):
            return self._steps(int(n))

    def run_stage(self, name=None):
        """Runs the present stage to its end; with `name`, runs on until that stage has ended."""
        with self._one_driver("run_stage"):
            self._run_stage(name)

    def _run_stage(self, name):
        if name is None:
            self._steps(None, within_stage=True)
            return
        if name not in self.scenario.stages:
            raise ValueError(f"run_stage: no stage \"{name}\" (stages: {', '.join(self.scenario.stages)})")
        if self.stage is None or self.scenario.stages.index(name) < self._run.stage_index:
            raise ValueError(f"run_stage: stage \"{name}\" has already ended")
        while self.stage != name:
            self._steps(None, within_stage=True)
        self._steps(None, within_stage=True)

    def run(self, until=None, every=1, callback=None):
        """Runs the stages. Without arguments: to the end, as `dembond run`. With `callback`
        and/or `until` (functions of the Simulation), every `every` steps callback(sim) is
        called, then until(sim) is asked: True stops (the run stays open, to be stepped on or
        finished). Returns True if `until` stopped it, False if the run ended."""
        with self._one_driver("run"):
            return self._drive(until, every, callback)

    def _drive(self, until, every, callback):
        if until is None and callback is None:
            self._steps(None)
            return False
        if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
            raise ValueError(f"run: every must be an int >= 1, got {every!r}")
        try:
            while not self._run.done:
                self._steps(int(every))
                if callback is not None:
                    callback(self)
                if until is not None and until(self):
                    return True
        except KeyboardInterrupt:  # raised in a callback: the run ends as on Ctrl-C in a step
            self._run.interrupt()
            raise
        return False

    def every(self, n, fn):
        """Calls fn(sim) every n steps from now on, inside whatever steps the run: step(),
        run_stage(), run() (before run()'s own callback and until when both fall on one
        step), across stage ends, until the run is done, as YADE's PyRunner(iterPeriod=n)
        runs inside O.run(). The steps are counted from this call. Returns a Runner;
        runner.cancel() stops it. Several runners due at one step run in the order attached.
        A KeyboardInterrupt raised in fn ends the run as Ctrl-C does; another exception stops
        the stepping with the run still open."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"every: n must be an int >= 1 (steps), got {n!r}")
        if not callable(fn):
            raise TypeError(f"every: fn must be callable (a function of the Simulation), got {type(fn).__name__}")
        runner = Runner(int(n), fn, self._runners)
        self._runners.append(runner)
        return runner

    def _steps(self, n, within_stage=False):
        """Up to n steps (None: no limit) or, within_stage, to the present stage's end, the
        runners of every() called when they are due; returns the steps taken (None for n =
        None without runners)."""
        if not self._runners:  # the engine's loop alone, with the GIL released throughout
            if n is not None:
                return self._run.step(n, within_stage)
            self._run.run_stage() if within_stage else self._run.run_to_end()
            return None
        stage, taken = self._run.stage_index, 0
        while not self._run.done and (n is None or taken < n):
            runners = list(self._runners)
            chunk = min(r._left for r in runners)
            if n is not None:
                chunk = min(chunk, n - taken)
            got = self._run.step(chunk, within_stage)
            taken += got
            for r in runners:
                r._left -= got
            try:
                for r in runners:
                    if r._left <= 0 and r.active and not self._run.done:
                        r._left = r.n
                        r.fn(self)
            except KeyboardInterrupt:  # as in a run() callback: the run ends as on Ctrl-C
                self._run.interrupt()
                raise
            if got == 0 or (within_stage and self._run.stage_index != stage):
                break
        return taken

    def finish(self):
        """Ends the run now (the open stage ends "finished"); returns the result."""
        with self._one_driver("finish"):
            return self._run.finish()

    def checkpoint(self, path=None):
        """Writes the run folder's checkpoint.bin now. With `path`: then copies the run folder
        there, a branch point that Simulation.restore(path) continues from. Returns the folder."""
        self._run.checkpoint()
        if path is None or os.path.abspath(path) == os.path.abspath(self.out):
            return self.out
        shutil.copytree(self.out, path, dirs_exist_ok=True, ignore=shutil.ignore_patterns(".dembond.lock"))
        return os.fspath(path)

    def _end_if_stopped(self):
        """A run that a signal stopped between steps ends "interrupted" (its files complete),
        as it would have inside a step; the engine's own finish would say "ok"."""
        run = self.__dict__.get("_run")
        if self.__dict__.get("_stopped_by") is not None and run is not None and not run.done:
            run.interrupt()

    def __del__(self):
        self._end_if_stopped()

    def __enter__(self):
        return self

    def __exit__(self, kind, value, traceback):
        if kind is not None and issubclass(kind, KeyboardInterrupt) and not self._run.done:
            self._run.interrupt()  # Ctrl-C (or SIGTERM) between steps: "interrupted", as inside one
        self.finish()
        return False

    # -- state (the properties of _STATE below) --------------------------------------------
    def group(self, name):
        """A boolean mask of the disks in the group."""
        return self._run.group_mask(name)

    def bonds(self):
        """The bonds now, a dict of arrays: i, j, beta_over_alpha, intact (crack not grown past
        its initial length), fn, fs, moment, alpha, beta, radius. Broken bonds are gone."""
        return self._run.bonds()

    def contacts(self):
        """The touching pairs now, a dict of arrays: i, j, overlap (m), fs (shear force, N/m)."""
        return self._run.contacts()

    def stress(self):
        """Average stress of eq. 6 (tension positive, Pa): {"total", "contact", "bond"} 2x2 arrays."""
        return self._run.stress()

    def sample(self):
        """The series columns (docs/output-format.md) for the present state, as a dict."""
        return self._run.sample()

    def series(self):
        """The series.csv rows written so far, as a dict of numpy columns (or a DataFrame)."""
        return read_series(os.path.join(self.out, "series.csv"))

    # -- changes between steps -----------------------------------------------------------------
    def set_cell(self, **controls):
        """The cell's loading from now on, with the keys of [stage.cell]: rate_xx, rate_yy,
        rate_xy (1/s), stress_xx, stress_yy, stress_xy (Pa, tension positive), pressure (Pa),
        max_rate (1/s); a value None releases that component. It merges: the components named
        change, the others keep their present control (the stage's or an earlier call's), so
        set_cell(rate_xy=1.0) shears on under a stress servo of xx and yy. The servos restart.
        The values are checked, with the controls kept, as the scenario reader checks
        [stage.cell] (finite; a stress servo needs max_rate > 0; no pressure servo beside a
        normal stress servo); a call that raises changes nothing."""
        changes = []
        for key, value in controls.items():
            if key == "max_rate":
                changes.append(("max_rate", "rate", float(value)))
                continue
            if key == "pressure":
                mode, component = ("none" if value is None else "stress"), "pressure"
            else:
                mode, _, component = key.partition("_")
                if mode not in ("rate", "stress") or component not in ("xx", "yy", "xy"):
                    raise ValueError(f"set_cell: unknown key {key!r}: expected rate_xx, stress_yy, ..., pressure, max_rate")
                if value is None:
                    mode = "none"
            changes.append((component, mode, 0.0 if value is None else float(value)))
        self._run.set_cell(changes)

    def set_wall(self, name, velocity=None, force=None, stress=None, max_speed=None):
        """A wall's control from now on: a velocity (m/s), or a servo to a compressive force (N/m)
        or stress (Pa) capped at max_speed (m/s). It replaces the wall's whole control: what is
        not given is gone (set_wall("top", velocity=(0, -1)) ends a servo). Other walls keep
        theirs."""
        self._run.set_wall(name, velocity, force, stress, max_speed)

    def fix(self, group, velocity=(0.0, 0.0), omega=0.0):
        """Prescribes the group's velocity (m/s) and angular velocity (rad/s) from now on,
        replacing the group's earlier prescription (other groups keep theirs)."""
        self._run.fix(group, tuple(velocity), float(omega))

    def free(self, group):
        """Releases a group prescribed by fix() or by the stage."""
        self._run.free(group)

    def push(self, group, force=None):
        """A constant force (fx, fy) in N/m on the group from now on, shared equally by its
        disks (as [[stage.force]]), replacing the group's earlier force (other groups keep
        theirs); None removes the group's force."""
        self._run.push(group, None if force is None else tuple(float(f) for f in force))

    def set_damping(self, local):
        """Cundall's local damping from now on, in [0, 1)."""
        self._run.set_damping(float(local))

    def set_material(self, **values):
        """Disk material parameters (kn, ks, wall_kn in N/m^2; friction; damping_ratio): the
        keys given change, the others keep their values. Every key is checked before any is
        kept: a call that raises changes nothing."""
        self._run.set_material([(key, float(value)) for key, value in values.items()])

    def set_bond_material(self, material=0, **values):
        """Bond material parameters (T in J/m^2, crack_speed in m/s, tensile_strength in N/m,
        damping_ratio) of bond material `material` (0: the scenario's [bonding]): the keys
        given change, the others keep their values; a call that raises changes nothing."""
        self._run.set_bond_material([(key, float(value)) for key, value in values.items()], int(material))

    def break_bond(self, k):
        """Removes bond k (an index into bonds())."""
        self._run.break_bond(_index(k, "break_bond: k"))

    def add_bond(self, i, j, alpha=0.5, crack_fraction=0.0, material=0):
        """Bonds disks i and j, unstressed at their present distance; returns its index. A
        pair already bonded is a ValueError."""
        return self._run.add_bond(_index(i, "add_bond: i"), _index(j, "add_bond: j"), float(alpha), float(crack_fraction),
                                  _index(material, "add_bond: material"))

    def __repr__(self):
        return f"<dembond.Simulation {self.scenario.name} stage={self.stage} step={self.step_count} out={self.out}>"

class Runner:
    """A function that a Simulation calls every `n` steps (Simulation.every): `n`, `fn`,
    `active`; cancel() stops it."""

    def __init__(self, n, fn, runners):
        self.n, self.fn = n, fn
        self._left = n  # steps until it is next called
        self._runners = runners

    @property
    def active(self):
        return self in self._runners

    def cancel(self):
        """Stops the calls (at once, also from inside a call)."""
        if self in self._runners:
            self._runners.remove(self)

    def __repr__(self):
        return f"<dembond.Runner every {self.n} steps: {getattr(self.fn, '__name__', self.fn)!r}{'' if self.active else ' (cancelled)'}>"


class _Release:
    """Releases a held lock on leaving a `with` block."""

    def __init__(self, lock):
        self._lock = lock

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._lock.release()
        return False


def _index(value, what):
    """An index as an int: an integer (numpy's too), not a bool and not a float, which int()
    truncated (add_bond(1.7, 2) bonded disk 1; break_bond(True) broke bond 1)."""
    if isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{what}: expected an integer index, got {value!r}")
    try:
        return operator.index(value)
    except TypeError:
        raise TypeError(f"{what}: expected an integer index, got {value!r}") from None


# The Simulation's properties that are the compiled run's: name, doc, writable.
_STATE = [
    ("done", "every stage has ended (or the run was finished)", False),
    ("result", "status, error, warnings, wall_seconds", False),
    ("stage", "the present stage's name (None once done)", False),
    ("time", "simulated time, s", False),
    ("step_count", "steps since the run's (or recording's) start", False),
    ("dt", "time step, s", False),
    ("x", "(N, 2) positions, m, a writable view", True),
    ("v", "(N, 2) velocities (about the cell's mean field), m/s, a writable view", True),
    ("omega", "(N,) angular velocities, rad/s, a writable view", True),
    ("radius", "(N,) m, a view", False),
    ("mass", "(N,) kg per m of thickness, a copy", False),
    ("force", "(N, 2) N/m, a view", False),
    ("moment", "(N,) N m/m, a view", False),
    ("theta", "(N,) accumulated rotation, rad, a view", False),
    ("cell", "the cell matrix h (columns: the cell's edges), m, a copy", False),
    ("groups", "the group names", False),
]
for _name, _doc, _writable in _STATE:
    setattr(Simulation, _name, _delegated(_name, _doc, _writable))
