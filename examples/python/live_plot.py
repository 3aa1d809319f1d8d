#!/usr/bin/env python3
"""A live matplotlib plot of the pressure p and the shear stress tau while the sample is
sheared. On a screen the figure updates as the run goes; headless (MPLBACKEND=Agg) it is
saved as OUT_DIR/live/p_tau.png. Usage: live_plot.py [OUT_DIR]  (DEMBOND_EXAMPLE_QUICK=1: tiny)"""
import os
import pathlib
import sys

import matplotlib
import matplotlib.pyplot as plt

import dembond

here = pathlib.Path(__file__).resolve().parent
quick = os.environ.get("DEMBOND_EXAMPLE_QUICK") == "1"
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/python-examples") / "live"
interactive = matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo", "template")

sim = dembond.Simulation(dembond.load(here / "sample.toml", set={"packing.count": 40} if quick else {}), out=out)
sim.run_stage("compact")
sim.set_cell(rate_xy=2.0)
steps = 200 if quick else 5000

fig, ax = plt.subplots()
lines = {name: ax.plot([], [], label=name)[0] for name in ("p", "tau")}
ax.set_xlabel("shear strain gamma")
ax.set_ylabel("stress (Pa)")
ax.legend()
curve = {"gamma": [], "p": [], "tau": []}


def draw(s):
    row = s.sample()
    for name in curve:
        curve[name].append(row[name])
    for name, line in lines.items():
        line.set_data(curve["gamma"], curve[name])
    if interactive:
        ax.relim()
        ax.autoscale_view()
        plt.pause(0.001)


start = sim.step_count
sim.run(until=lambda s: s.step_count - start >= steps, every=20, callback=draw)
sim.finish()
ax.relim()
ax.autoscale_view()
fig.savefig(out / "p_tau.png", dpi=100)
print(f"{len(curve['p'])} points, peak tau {max(curve['tau']):.4g} Pa; figure {out / 'p_tau.png'}")
if interactive:
    plt.show()
