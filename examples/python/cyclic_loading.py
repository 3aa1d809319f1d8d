#!/usr/bin/env python3
"""A custom cyclic shear in a few lines: the shear rate flips sign whenever the shear strain
e12 reaches +-amplitude, and the run stops when a tenth of the bonds have broken (or after
`cycles` cycles). Usage: cyclic_loading.py [OUT_DIR]  (DEMBOND_EXAMPLE_QUICK=1: a tiny run)"""
import os
import pathlib
import sys

import dembond

here = pathlib.Path(__file__).resolve().parent
quick = os.environ.get("DEMBOND_EXAMPLE_QUICK") == "1"
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/python-examples") / "cyclic"

sample = dembond.load(here / "sample.toml", set={"packing.count": 40} if quick else {})
sim = dembond.Simulation(sample, out=out)
sim.run_stage("compact")                      # the TOML's preparation
bonds0 = sim.sample()["bonds_intact"]
amplitude, rate, cycles = (2e-4, 2.0, 1) if quick else (2e-3, 1.0, 5)
state = {"sign": 1.0, "reversals": 0}
sim.set_cell(rate_xy=rate)


def reverse_at_amplitude(s):
    e12 = s.sample()["e12"]
    if state["sign"] * e12 >= amplitude:      # the turning point: shear back
        state["sign"] = -state["sign"]
        state["reversals"] += 1
        s.set_cell(rate_xy=state["sign"] * rate)


def enough(s):
    return s.sample()["bonds_intact"] < 0.9 * bonds0 or state["reversals"] >= 2 * cycles


sim.run(until=enough, every=10, callback=reverse_at_amplitude)
sim.finish()
row = sim.sample()
print(f"{state['reversals']} reversals, {sim.step_count} steps, bonds {bonds0:.0f} -> {row['bonds_intact']:.0f}, "
      f"tau = {row['tau']:.4g} Pa; series in {out / 'series.csv'}")
