#!/usr/bin/env python3
"""Reading a run folder back (of `dembond run` or of a script): the summary, the series as
numpy columns (a pandas DataFrame when pandas is installed), the breaks and the final
packing. Usage: read_run.py [RUN_DIR]; without one, runs the sample first (quick with
DEMBOND_EXAMPLE_QUICK=1) into OUT_DIR/read-run."""
import os
import pathlib
import sys

import numpy as np

import dembond

here = pathlib.Path(__file__).resolve().parent
quick = os.environ.get("DEMBOND_EXAMPLE_QUICK") == "1"
folder = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/python-examples")
if not (folder / "summary.json").exists():  # no run there yet: make a short one
    folder = folder / "read-run"
    sim = dembond.Simulation(dembond.load(here / "sample.toml", set={"packing.count": 40} if quick else {}), out=folder)
    sim.run_stage("compact")
    sim.step(100)
    sim.finish()

run = dembond.read_run(folder)
summary, series = run["summary"], run["series"]
print(f"{summary['name']}: {summary['status']}, {summary['steps']} steps, {summary['disks']} disks, "
      f"{len(series['step'])} rows")
for stage in summary["stages"]:
    print(f"  stage {stage['name']}: {stage['steps']} steps, ended by {stage['end_reason']}")
p = np.asarray(series["p"])
print(f"  p from {p[0]:.4g} to {p[-1]:.4g} Pa (max {p.max():.4g}); "
      f"{len(run['breaks']['step']) if run['breaks'] is not None else 0} bonds broke; "
      f"final packing of {len(run['final_packing']['r'])} disks")
