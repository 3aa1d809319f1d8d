#!/usr/bin/python3
"""Test of the seed and size study's table (report/dembond_report/seed_study.py) and of how the
report shows it (make_report.study_table, shear.seed_study_claims), on run folders whose shear
curves are made so that every number of the table is known by hand; and how the normally
consolidated claims rest on a hand-made stored study (shear.rest_on_study, NC_STUDY below).

    /usr/bin/python3 tests/report/test_seed_study.py

Per seed s = 1, 2, 3 at 100 disks, sheared to gamma = 0.8: the normally consolidated residual is
10 kPa (tau constant), the over-consolidated tau 12.5 kPa x (1 + 0.01 (s - 2)) up to gamma = 0.4
and 10 kPa after, so its peak over the NC residual is 1.2375, 1.25, 1.2625 (mean 1.25, Student's
t interval 1.25 -+ 4.303 x 0.0125 / sqrt(3)); without bonds tau is 8 kPa throughout (ratio 1).
Seed 4 lacks its unbonded runs and seed 5's shear-oc failed: neither is a row. Prints one line
per check and exits non-zero if one fails.
"""

from __future__ import annotations

import csv
import json
import math
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(ROOT / "report"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import checks  # noqa: E402
import make_report  # noqa: E402
from checks import check  # noqa: E402
from dembond_report import common, seed_study, shear  # noqa: E402



def write_run(folder: Path, tau_of_gamma, dev: float, status="ok"):
    """A run folder: compaction rows (gamma 0), then 161 shear rows to gamma = 0.8 in which ev
    changes linearly by dev, and the clusters before shear."""
    folder.mkdir(parents=True)
    (folder / "summary.json").write_text(json.dumps({"status": status}))
    with open(folder / "series.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["stage", "ev", "p", "tau", "gamma", "bonds_intact"])
        for k in range(5):
            w.writerow(["compact", 0.01 * k, 1e4 * k, 0.0, 0.0, 100 - k])
        for k in range(161):
            g = 0.005 * k
            w.writerow(["shear", 0.04 + dev * g / 0.8, 5.0e4, tau_of_gamma(g), g, 90])
    with open(folder / "clusters_before_shear.csv", "w", newline="") as f:
        f.write("cluster,size,gyration_radius,x,y,spans\n0,4,2.0,0,0,0\n1,9,3.0,0,0,0\n")


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "paper"
        study = out / "study"
        for seed in range(1, 6):
            sample = f"seed{seed}-n100"
            plateau = 12500.0 * (1 + 0.01 * (seed - 2))
            write_run(study / "shear-nc" / sample, lambda g: 1.0e4, dev=0.02)
            write_run(study / "shear-oc" / sample, lambda g, h=plateau: h if g < 0.4 else 1.0e4, dev=-0.01,
                      status="failed" if seed == 5 else "ok")
            if seed != 4:
                for name in ("shear-nc-unbonded", "shear-oc-unbonded"):
                    write_run(study / name / sample, lambda g: 8000.0, dev=0.0)
        for name in make_report.STUDY_SECTIONS:
            (out / name).mkdir()
        manifest = {"command": "dembond paper --full --study-seeds 1,2,3,4,5 --study-disks 100 --study-gamma 0.8",
                    "version": "dembond test", "started": "2026-12-15T18:00:00Z", "seeds": [1, 2, 3, 4, 5], "disks": 100}
        (study / "study.json").write_text(json.dumps(manifest))

        check("samples with all four run folders", seed_study.samples(study) == [(s, 100) for s in (1, 2, 3, 5)],
              seed_study.samples(study))
        make_report.study_table(out)
        with open(study / "seeds.csv") as f:
            rows = list(csv.DictReader(f))
        check("one row per complete sample (seed 4 incomplete, seed 5 failed)", [r["seed"] for r in rows] == ["1", "2", "3"],
              [r["seed"] for r in rows])
        ratios = [float(r["peak_over_residual"]) for r in rows]
        check("OC peak over NC residual by hand", all(abs(a - b) < 1e-9 for a, b in zip(ratios, (1.2375, 1.25, 1.2625))),
              ratios)
        check("unbonded ratio 1", all(float(r["unbonded_peak_over_residual"]) == 1.0 for r in rows))
        check("volume changes and their signs", all(abs(float(r["nc_dev"]) - 0.02) < 1e-12 and abs(float(r["oc_dev"]) + 0.01) < 1e-12
                                                  and r["nc_contracts"] == "1" and r["oc_dilates"] == "1" for r in rows))
        check("peak position before gamma = 0.4", all(float(r["oc_gamma_peak"]) < 0.4 for r in rows))
        check("sheared to 0.8", all(abs(float(r["gamma_max"]) - 0.8) < 1e-12 for r in rows))
        check("state before shear: the last compaction row", all(float(r["nc_bonds_before"]) == 96 for r in rows))
        check("seeds.json is the manifest", json.loads((study / "seeds.json").read_text()) == manifest)
        check("the study's sections: shear-nc, shear-oc, shear-nc-unbonded",
              make_report.STUDY_SECTIONS == ("shear-nc", "shear-oc", "shear-nc-unbonded"), make_report.STUDY_SECTIONS)
        for section in make_report.STUDY_SECTIONS:
            for name in ("seeds.csv", "seeds.json"):
                check(f"{name} copied into {section}",
                      (out / section / name).read_bytes() == (study / name).read_bytes())

        claims = shear.seed_study_claims(out / "shear-oc")
        by_text = {cl["quantity"]: cl for cl in claims}
        check("the study claims that shear-oc's own claims rest on are left to rest_on_study",
              not any(cl["paper"].startswith("1.25") or cl["quantity"].startswith("OC: −(change of εv)") for cl in claims),
              list(by_text))
        # the 1.25 claim: shear-oc's own claim, resting on the study (a run claim by hand)
        own = common.claim("smoothed peak τ / residual of shear-nc", 1.5, "1.25", False)
        peak = [cl for cl in shear.rest_on_study(out / "shear-oc", own, *shear.PEAK_CLAIM[::3])
                if cl["quantity"].startswith("smoothed peak τ / residual of shear-nc, 3 seeds at 100 disks")]
        half = 4.302652729911275 * 0.0125 / math.sqrt(3)
        check("claims labelled as this run's study", all("this run's study (dembond paper --full), 2026-12-15" in q
                                                         for q in by_text), list(by_text))
        check("1.25 claim reproduced with the hand interval",
              bool(peak) and peak[0]["holds"] is True and f"{1.25 - half:.3g}" in peak[0]["ours"]
              and f"{1.25 + half:.3g}" in peak[0]["ours"], peak)
        unbonded = [cl for q, cl in by_text.items() if q.startswith("without bonds")]
        check("no-effect-without-bonds claim: all equal to 1, reproduced", bool(unbonded) and unbonded[0]["holds"] is True,
              unbonded)
        # a stored sensitivity study beside it: the same claims, labelled, outside the verdict
        (out / "shear-oc" / "seeds-exact.csv").write_bytes((out / "shear-oc" / "seeds.csv").read_bytes())
        sens = shear.sensitivity_claims(out / "shear-oc")
        check("sensitivity claims: as many as the study's, each labelled with its choice and file",
              len(sens) == len(claims) + len(shear.RESTED_CLAIMS) and all(cl["quantity"].startswith('sensitivity study (outside the verdict), '
                                                                         'with damage_law = "exact"')
                                                and "seeds-exact.csv" in cl["quantity"] for cl in sens),
              [cl["quantity"] for cl in sens])
        check("sensitivity claims: not counted (holds None), verdict in words",
              all(cl["holds"] is None for cl in sens) and any(cl["ours"].endswith("reproduced") for cl in sens))
        (out / "shear-oc" / "seeds-exact.csv").unlink()
        above = [cl for cl in claims if cl["quantity"].startswith("OC peak / NC residual, 3 seeds")
                 and cl["paper"].startswith("> 1")]
        check("> 1 claim reproduced too", bool(above) and above[0]["holds"] is True, above)
        # a later --full with other seeds into the same folder: only its own samples are tabulated
        manifest2 = dict(manifest, seeds=[2, 3])
        (study / "study.json").write_text(json.dumps(manifest2))
        make_report.study_table(out)
        with open(study / "seeds.csv") as f:
            check("only the manifest's samples", [r["seed"] for r in csv.DictReader(f)] == ["2", "3"])
        # a batch without the study: the table of the earlier --full leaves shear-oc
        (study / "study.json").unlink()
        make_report.study_table(out)
        check("no study: the sections' tables of the earlier --full removed (the stored one is copied instead)",
              not any((out / section / name).exists() for section in make_report.STUDY_SECTIONS
                      for name in ("seeds.csv", "seeds.json")))
        # a study of a bonding choice (seed-study --bonded-only): seed 4, without unbonded runs,
        # is a row; its unbonded columns are empty until taken from a stored table by seed
        bonded = seed_study.rows(study, names=seed_study.BONDED)
        check("bonded-only: seeds 1-4 are rows (5 failed)", [r["seed"] for r in bonded] == [1, 2, 3, 4],
              [r["seed"] for r in bonded])
        check("bonded-only: seed 4's unbonded columns empty", math.isnan(bonded[3]["unbonded_nc_residual"]))
        stored = Path(tmp) / "stored.csv"
        stored.write_text("seed,disks,unbonded_nc_residual,unbonded_peak_over_residual\n4,100,7000,1.5\n1,100,,\n")
        seed_study.take_unbonded(bonded, stored)
        check("take_unbonded fills seed 4 from the stored row",
              bonded[3]["unbonded_nc_residual"] == 7000.0 and bonded[3]["unbonded_peak_over_residual"] == 1.5)
        check("take_unbonded keeps a row's own numbers where the stored cell is empty",
              bonded[0]["unbonded_nc_residual"] == 8000.0, bonded[0]["unbonded_nc_residual"])
        summary = (study / "summary.md").read_text()
        check("summary names the command", manifest2["command"] in summary, summary[:300])
        rest_on_study_checks(Path(tmp) / "verdicts")
        add_runs_checks(Path(tmp) / "added")
        oc_rest_checks(Path(tmp) / "oc")
    return checks.finish()


# A stored study by hand for the normally consolidated claims: at 244 disks the peak over the
# own residual is 1.40, 1.45, 1.50 (interval 1.45 -+ 4.303 x 0.05 / sqrt(3): above 1.1, no
# peak not reproduced), at 2000 disks 1.02, 1.03, 1.04 (1.03 -+ 0.0248: below 1.1, reproduced);
# nc_dev 0.1 (no spread) and 0.05, 0.06, 0.07; no unbonded columns.
NC_STUDY = ("seed,disks,nc_peak_over_own_residual,nc_dev\n1,244,1.40,0.1\n2,244,1.45,0.1\n3,244,1.50,0.1\n"
            "1,2000,1.02,0.05\n2,2000,1.03,0.06\n3,2000,1.04,0.07\n")
STORED = {"command": "seed-study", "version": "dembond test", "started": "2026-12-15T18:00:00Z", "stored": True}


def nc_run(folder: Path, tau_of_gamma, study: str):
    """A normally consolidated run of 244 disks and the stored study beside it."""
    write_run(folder, tau_of_gamma, dev=0.02)
    (folder / "summary.json").write_text(json.dumps({"status": "ok", "disks": 244}))
    (folder / "seeds.csv").write_text(study)
    (folder / "seeds.json").write_text(json.dumps(STORED))


def rest_on_study_checks(root: Path):
    """shear-nc's claims rest on the study's largest sample where it measures them; the run's
    own claims are then shown outside the verdict; unmeasured claims are the run's, and say so."""
    # rises to 15 kPa by gamma = 0.04, holds it to 0.2, then 10 kPa: a peak of 1.5 x the residual
    peaked = lambda g: 1.5e4 * min(g / 0.04, 1.0) if g < 0.2 else 1.0e4  # noqa: E731
    run = root / "shear-nc"
    nc_run(run, peaked, NC_STUDY)
    claims = shear.claims(run)
    by = {cl["quantity"]: cl for cl in claims}
    own = [cl for q, cl in by.items() if q.startswith("smoothed peak τ / residual, this run (244 disks)")]
    check("no peak: this run's claim outside the verdict, saying it does not hold and that the study contradicts it",
          len(own) == 1 and own[0]["holds"] is None and ": does not hold;" in own[0]["quantity"]
          and "rests on the seed and size study at 2000 disks (it contradicts this run)" in own[0]["quantity"]
          and own[0]["ours"] > 1.4, list(by))
    half = 4.302652729911275 * 0.01 / math.sqrt(3)
    large = [cl for q, cl in by.items() if q.startswith("smoothed peak τ / residual, 3 seeds at 2000 disks (stored")]
    check("no peak: decided by the 2000-disk study with the hand interval",
          len(large) == 1 and large[0]["holds"] is True and f"{1.03 - half:.3g} to {1.03 + half:.3g}: reproduced"
          in large[0]["ours"] and large[0]["paper"] == f"gradual rise, no peak (< {shear.NO_PEAK:g})", large)
    small = [cl for q, cl in by.items() if q.startswith("smoothed peak τ / residual, 3 seeds at 244 disks")]
    check("no peak: the 244-disk study in words, outside the verdict",
          len(small) == 1 and small[0]["holds"] is None and not small[0]["undecided"]
          and small[0]["ours"].endswith(": not reproduced")
          and small[0]["quantity"].endswith("outside the verdict: the study at 2000 disks decides"), small)
    dev = [cl for q, cl in by.items() if q.startswith("change of εv during shear, this run")]
    check("volume change: this run's claim agrees with the study, which decides",
          len(dev) == 1 and dev[0]["holds"] is None and "(it agrees)" in dev[0]["quantity"]
          and any(q.startswith("change of εv during shear, 3 seeds at 2000 disks") and cl["holds"] is True
                  for q, cl in by.items()), [q for q in by if q.startswith("change of εv")])
    unmeasured = [cl for q, cl in by.items() if "does not measure it" in q]
    check("rise and levelling: this run decides, saying the study does not measure them",
          len(unmeasured) == 2 and all(cl["holds"] is True for cl in unmeasured), [cl["quantity"] for cl in unmeasured])
    check("the verdict rests on the study: reproduced", shear.verdict(run) == "reproduced", common.reason(claims))
    # the same run without the study: its own peak decides
    (run / "seeds.csv").unlink()
    check("without the study the run's peak decides: partly", shear.verdict(run) == "partly")
    # a study whose 2000-disk interval lies across 1.1: undecided, not counted, named in the reason
    nc_run(root / "across" / "shear-nc", peaked, NC_STUDY.replace("1.02,", "1.05,").replace("1.04,", "1.15,"))
    claims = shear.claims(root / "across" / "shear-nc")
    pending = [cl for cl in claims if cl["undecided"]]
    own = [cl for cl in claims if cl["quantity"].startswith("smoothed peak τ / residual, this run")]
    check("across the limit: the 2000-disk claim undecided and counted as such, this run's claim says so",
          len(pending) == 1 and pending[0]["short"] == "smoothed peak τ / residual, 3 seeds at 2000 disks"
          and len(own) == 1 and own[0]["quantity"].endswith("(it leaves it undecided at this n)"),
          [cl["quantity"] for cl in claims])
    check("across the limit: the reason names it", common.reason(claims).endswith(
        "undecided at this n: smoothed peak τ / residual, 3 seeds at 2000 disks"), common.reason(claims))
    # without bonds the study's columns are unbonded_*: this study has none, so the run decides
    # "levels out" (tau still climbing over the last 30 %: 1e4 (1 + gamma), not levelled)
    unbonded = root / "shear-nc-unbonded"
    nc_run(unbonded, lambda g: 1.0e4 * (1 + g), NC_STUDY)
    level = [cl for cl in shear.claims(unbonded) if cl["quantity"].startswith("change of τ over the last 30 %")]
    check("unbonded: levels out decided by the run (fails), saying the study does not measure it",
          len(level) == 1 and level[0]["holds"] is False and "does not measure it" in level[0]["quantity"], level)


# tau = 1e4 (1 + gamma) to gamma = 0.8: over the last 30 % (gamma >= 0.56) the residual is
# 1e4 x 1.68 and tau rises by 1e4 x 0.24, a change of 0.24 / 1.68 = 0.142857 of the residual
CLIMB = 0.24 / 1.68


def add_runs_checks(root: Path):
    """seed-study --only shear-nc-unbonded --add-to: the unbonded NC run's own columns added to
    a stored table by (seed, disks); the stored columns compared with the new runs, not changed."""
    stored = root / "stored"
    stored.mkdir(parents=True)
    # seed 1: unbonded_nc_dev equal to the new run's (0.02), seed 2: not (0.5); seed 3 has no run
    (stored / "seeds.csv").write_text("seed,disks,peak_over_residual,unbonded_nc_dev\n1,100,1.2,0.02\n"
                                      "2,100,1.3,0.5\n3,100,1.4,0.1\n")
    (stored / "seeds.json").write_text(json.dumps(STORED))
    for seed in (1, 2):
        write_run(root / "runs" / "shear-nc-unbonded" / f"seed{seed}-n100", lambda g: 1.0e4 * (1 + g), dev=0.02)
    entry = seed_study.add_runs(stored / "seeds.csv", root / "runs", root / "out", {"command": "seed-study --only",
                                "version": "dembond new", "started": "2026-12-25T13:00:00Z"}, ["shear-nc-unbonded"])
    with open(root / "out" / "seeds.csv") as f:
        rows = list(csv.DictReader(f))
    check("add_runs: the columns the table lacked are added, in order",
          entry["columns"] == ["unbonded_nc_residual", "unbonded_nc_peak_over_own_residual", "unbonded_nc_level"],
          entry["columns"])
    check("add_runs: levelling by hand (0.142857), empty where no run",
          [r["unbonded_nc_level"] for r in rows] == [f"{CLIMB:.6g}", f"{CLIMB:.6g}", ""], [r["unbonded_nc_level"] for r in rows])
    check("add_runs: stored columns kept", [r["unbonded_nc_dev"] for r in rows] == ["0.02", "0.5", "0.1"]
          and [r["peak_over_residual"] for r in rows] == ["1.2", "1.3", "1.4"])
    check("add_runs: the comparison names the cell that differs and counts the equal one",
          entry["check"].startswith("1 of 2 cells of the stored columns") and "seed 2 n 100 unbonded_nc_dev: stored 0.5, new 0.02" in entry["check"],
          entry["check"])
    meta = json.loads((root / "out" / "seeds.json").read_text())
    check("add_runs: seeds.json keeps the stored provenance and adds the entry",
          meta["started"] == STORED["started"] and meta["added"][-1]["version"] == "dembond new", meta)
    label = common_stats().study_source(root / "out" / "seeds.json", "seeds.csv", "unbonded_nc_level")
    check("the label of an added column names its runs' date and version",
          label.endswith("seeds.csv; unbonded_nc_level from later runs, 2026-12-25, dembond new"), label)
    check("the label of a stored column does not",
          common_stats().study_source(root / "out" / "seeds.json", "seeds.csv", "peak_over_residual").endswith("seeds.csv"))
    # shear-nc-unbonded's "levels out" now rests on the study's column: 0.142857 at both seeds (no
    # spread): not reproduced at 100 disks, this run (tau flat: levels out) outside the verdict
    run = root / "shear-nc-unbonded"
    nc_run(run, lambda g: 8000.0, (root / "out" / "seeds.csv").read_text())
    (run / "seeds.json").write_bytes((root / "out" / "seeds.json").read_bytes())
    claims = shear.claims(run)
    level = [cl for cl in claims if cl["quantity"].startswith("change of τ over the last 30 % of γ / residual")]
    check("unbonded levelling: this run outside the verdict, the study's column decides (fails)",
          len(level) == 2 and level[0]["holds"] is None and ": holds;" in level[0]["quantity"]
          and "(it contradicts this run)" in level[0]["quantity"] and level[1]["holds"] is False
          and "unbonded_nc_level from later runs" in level[1]["quantity"], [cl["quantity"] for cl in level])
    # an empty column is not a measurement: the run decides and says so
    (run / "seeds.csv").write_text("seed,disks,unbonded_nc_level\n1,100,\n2,100,\n")
    level = [cl for cl in shear.claims(run) if cl["quantity"].startswith("change of τ over the last 30 % of γ")]
    check("an empty study column: this run decides, saying the study does not measure it",
          len(level) == 1 and level[0]["holds"] is True and "does not measure it" in level[0]["quantity"], level)


def common_stats():
    from dembond_report import stats
    return stats


def oc_rest_checks(root: Path):
    """shear-oc's own claims rest on the study's largest sample where it measures the same
    number: e.g. its residual over the NC residual (0.95 +- 0.025 at 2000 disks: within 1 +- 0.1,
    reproduced) against this run's 1.2 (fails), outside the verdict; with every 2000-disk
    interval on the paper's side (the run's clusters are as compact as NC's: it fails that
    claim too, outside the verdict), the verdict is reproduced."""
    study = ("seed,disks,peak_over_residual,oc_residual_over_nc,oc_peak_over_own_residual,oc_dev,compactness_oc_over_nc\n"
             "1,244,1.5,1.2,1.3,0.01,0.9\n2,244,1.6,1.25,1.3,0.01,0.9\n3,244,1.7,1.3,1.3,0.01,0.9\n"
             "1,2000,1.24,0.94,1.2,-0.02,0.97\n2,2000,1.25,0.95,1.2,-0.021,0.97\n3,2000,1.26,0.96,1.2,-0.022,0.97\n")
    nc = root / "shear-nc"
    write_run(nc, lambda g: 1.0e4, dev=0.02)
    oc = root / "shear-oc"
    write_run(oc, lambda g: 1.5e4 if g < 0.4 else 1.2e4, dev=-0.01)
    (oc / "summary.json").write_text(json.dumps({"status": "ok", "disks": 244}))
    (oc / "seeds.csv").write_text(study)
    (oc / "seeds.json").write_text(json.dumps(STORED))
    claims = shear.claims(oc)
    by = {cl["quantity"]: cl for cl in claims}
    own = [cl for q, cl in by.items() if q.startswith("residual τ / residual of shear-nc, this run (244 disks)")]
    check("OC residual: this run (1.2, fails) outside the verdict, the 2000-disk study contradicts it",
          len(own) == 1 and own[0]["holds"] is None and ": does not hold;" in own[0]["quantity"]
          and "(it contradicts this run)" in own[0]["quantity"], list(by))
    large = [cl for q, cl in by.items() if q.startswith("residual τ / residual of shear-nc, 3 seeds at 2000 disks")]
    check("OC residual: decided by the 2000-disk study (reproduced)", len(large) == 1 and large[0]["holds"] is True, large)
    small = [cl for q, cl in by.items() if q.startswith("residual τ / residual of shear-nc, 3 seeds at 244 disks")]
    check("OC residual: the 244-disk study outside the verdict", len(small) == 1 and small[0]["holds"] is None, small)
    dev = [cl for q, cl in by.items() if q.startswith("change of εv during shear, 3 seeds at 2000 disks")]
    check("OC dilation rests on the study's oc_dev (all < 0 at 2000 disks: reproduced)",
          len(dev) == 1 and dev[0]["holds"] is True and dev[0]["paper"] == "< 0: dilates", dev)
    check("the study's other claims at 244 disks are outside the verdict",
          all(cl["holds"] is None for q, cl in by.items() if "at 244 disks" in q), [q for q in by if "at 244 disks" in q])
    check("no study claim twice", len(by) == len(claims), len(claims) - len(by))
    check("verdict: reproduced (every decided claim at 2000 disks holds)", shear.verdict(oc) == "reproduced",
          common.reason(claims))
    check("the reason says what the verdict rests on: five of this run's claims on the 2000-disk study",
          "; 5 of this run's claims rest on the seed and size study at 2000 disks" in common.reason(claims),
          common.reason(claims))


if __name__ == "__main__":
    sys.exit(main())
