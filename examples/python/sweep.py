#!/usr/bin/env python3
"""A sweep over one parameter with a table of results: the cement's modulus E, each sample
sheared to the same strain; the peak shear stress and the bonds broken per value.
Usage: sweep.py [OUT_DIR]  (DEMBOND_EXAMPLE_QUICK=1: tiny)"""
import os
import pathlib
import sys

import dembond

here = pathlib.Path(__file__).resolve().parent
quick = os.environ.get("DEMBOND_EXAMPLE_QUICK") == "1"
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/python-examples") / "sweep"
values = [2e7, 2e8] if quick else [1e7, 2e7, 5e7, 1e8, 2e8]  # Pa
target = 2e-4 if quick else 5e-3

print(f"{'E (Pa)':>10} {'peak tau (Pa)':>14} {'bonds broken':>13} {'steps':>7}")
for E in values:
    sets = {"bonding.E": E, **({"packing.count": 40} if quick else {})}
    sim = dembond.Simulation(dembond.load(here / "sample.toml", set=sets), out=out / f"E={E:g}")
    sim.run_stage("compact")
    sim.set_cell(rate_xy=2.0)
    peak = [0.0]

    def track(s):
        peak[0] = max(peak[0], s.sample()["tau"])

    sim.run(until=lambda s: s.sample()["gamma"] >= target, every=10, callback=track)
    sim.finish()
    print(f"{E:>10g} {peak[0]:>14.4g} {sim.sample()['bonds_broken']:>13.0f} {sim.step_count:>7d}")
