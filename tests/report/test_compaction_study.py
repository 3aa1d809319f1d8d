#!/usr/bin/python3
"""Test of the compaction seed study's table (report/dembond_report/compaction_study.py) and of
how the report shows it (compaction.study_claims through make_report.build_section, the
stored files copied into the run folder), on run folders whose series are made so that every
number is known by hand.

    /usr/bin/python3 tests/report/test_compaction_study.py

Per seed s = 1, 2, 3 at 100 disks, with d = 0.01 (s - 2) (so every quantity below that moves
with d has the sample standard deviation 0.01 x its factor, and the 95 % half-width is
t(0.975, 2) = 4.303 x that / sqrt(3)):
  compaction: 41 compact rows, ev = 0 .. 0.4; p = 1 kPa + 1 MPa x ev up to ev = 0.28, then a
    slope (2 + d) MPa (stiffening = 2 + d); p_bond / p = 0.9 + d up to ev = 0.04 (the first
    10 %), p_contact / p = 0.52 + d at ev = 0.4; unloaded to ev = 0.4 (0.3 + d) (permanent =
    0.3 + d); broken bonds 0 -> 10 + s, never falling.
  compaction-halfrate: the same compact rows with p x (0.98 - d) (halfrate_diff = 0.02 + d).
  compaction-x1.02 (the noise pair): the same compact rows with p x (0.998 - d / 2).
  The rate study (compaction-rates.csv, bins of 0.01 in ev: bin k holds the row ev = 0.01 k, the
  40 bins [0, 0.4) are covered by every run): p - p_other = (0.02 + d) p (halving) and
  (0.002 + d / 2) p (noise), largest in the last bin (ev = 0.39, centre 0.395); peak = the mean
  over the seeds of p at ev = 0.4.
  compaction-cemented: settle and rest (p = 10 kPa at the last rest row), then 31 compact rows
    ev = 0.40 .. 0.43 with p = 10 kPa + 1e8 (1 + d) (ev - 0.4) Pa (modulus over the loose
    sample's 1 MPa: 100 (1 + d)), p_bond / p = 0.6 + d, 200 (1 + d) bonds on 100 disks when
    cemented (4 (1 + d) per disk), the first bond breaking at ev = 0.42 (p / p_cement =
    201 + 200 d), 2 + s broken at the end, unloaded to ev = 0.4 + 0.03 (0.1 + d).
Seed 4's runs both failed (no row); seed 1 at 300 disks has only a compaction run (a group of
its own with n = 1, no interval; its cemented columns empty). Prints one line per check and
exits non-zero if one fails.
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
from dembond_report import compaction, compaction_study, stats  # noqa: E402

T975_2 = 4.302652729911275  # Student's t, 0.975 quantile, 2 degrees of freedom


def close(a, b, tol=1e-9):
    return a is not None and b is not None and math.isfinite(a) and abs(a - b) <= tol * max(1.0, abs(b))


COLUMNS = ["stage", "ev", "p", "p_contact", "p_bond", "bonds_intact", "bonds_broken", "clusters"]


def write_run(folder: Path, rows, disks=100, status="ok"):
    folder.mkdir(parents=True)
    (folder / "summary.json").write_text(json.dumps({"status": status, "disks": disks}))
    with open(folder / "series.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        w.writerows(rows)


def loose_p(ev, d):
    return 1e3 + 1e6 * ev if ev <= 0.28 + 1e-12 else 1e3 + 1e6 * 0.28 + (2 + d) * 1e6 * (ev - 0.28)


def compaction_rows(seed, scale=1.0):
    d = 0.01 * (seed - 2)
    rows = []
    for k in range(41):
        ev = 0.01 * k
        p = loose_p(ev, d) * scale
        share = 0.9 + d if k <= 4 else 0.48 - d if k == 40 else 0.5
        rows.append(["compact", ev, p, (1 - share) * p, share * p, 50, round(k * (10 + seed) / 40), 1])
    if scale == 1.0:
        for k in range(1, 6):
            ev = 0.4 - k * (0.4 - 0.4 * (0.3 + d)) / 5
            rows.append(["unload", ev, 1e5 / k, 1e5 / k, 0.0, 50, 10 + seed, 1])
    return rows


def cemented_rows(seed):
    d = 0.01 * (seed - 2)
    rows = [["settle", 0.1 * k, 2.5e3 * k, 2.5e3 * k, 0.0, 0, 0, 0] for k in range(5)]
    rows += [["rest", 0.4, 1e4, 1e4, 0.0, 0, 0, 0] for _ in range(3)]
    bonds = 200 * (1 + d)
    for k in range(31):
        ev = 0.4 + 0.001 * k
        p = 1e4 + 1e8 * (1 + d) * (ev - 0.4)
        broken = 0 if k < 20 else 2 + seed
        rows.append(["compact", ev, p, (0.4 - d) * p, (0.6 + d) * p, bonds - broken, broken, 3])
    for k in range(1, 4):
        rows.append(["unload", 0.43 - k * (0.03 - 0.03 * (0.1 + d)) / 3, 1e6 / k, 1e6 / k, 0.0, bonds - 5, 2 + seed, 3])
    return rows


def make_runs(runs: Path):
    for seed in (1, 2, 3):
        s = f"seed{seed}-n100"
        write_run(runs / "compaction" / s, compaction_rows(seed))
        d = 0.01 * (seed - 2)
        write_run(runs / "compaction-halfrate" / s, compaction_rows(seed, scale=0.98 - d))
        write_run(runs / "compaction-x1.02" / s, compaction_rows(seed, scale=0.998 - d / 2))
        write_run(runs / "compaction-cemented" / s, cemented_rows(seed))
    write_run(runs / "compaction" / "seed4-n100", compaction_rows(4), status="failed")
    write_run(runs / "compaction-cemented" / "seed4-n100", cemented_rows(4), status="failed")
    write_run(runs / "compaction" / "seed1-n300", compaction_rows(1), disks=300)


def interval(mean, sd, n=3, t=T975_2):
    half = t * sd / math.sqrt(n)
    return mean - half, mean + half


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        runs = tmp / "study" / "runs"
        make_runs(runs)
        check("samples with a compaction or cemented folder",
              compaction_study.samples(runs) == [(1, 100), (2, 100), (3, 100), (4, 100), (1, 300)],
              compaction_study.samples(runs))
        prov = {"command": "experiments/paper/studies/compaction-seeds --disks 100", "version": "dembond test",
                "started": "2026-12-20T14:00:00Z"}
        table = compaction_study.write(runs, tmp / "study", prov)
        check("one row per sample with a finished run (seed 4 failed)",
              [(r["seed"], r["disks"]) for r in table] == [(1, 100), (2, 100), (3, 100), (1, 300)],
              [(r["seed"], r["disks"]) for r in table])
        by = {(r["seed"], r["disks"]): r for r in table}
        for seed in (1, 2, 3):
            d = 0.01 * (seed - 2)
            r = by[(seed, 100)]
            want = {"bond_share_early": 0.9 + d, "contact_share_end": 0.52 + d, "permanent": 0.3 + d,
                    "stiffening": 2 + d, "broken_gain": 10 + seed, "broken_never_falls": 1, "halfrate_diff": 0.02 + d,
                    "cemented_bonds_per_disk": 4 * (1 + d), "cemented_p_cement": 1e4,
                    "cemented_modulus": 1e8 * (1 + d), "cemented_loose_modulus": 1e6,
                    "cemented_modulus_ratio": 100 * (1 + d), "cemented_elastic_ratio": 201 + 200 * d,
                    "cemented_breaks": 1, "cemented_bond_share_early": 0.6 + d, "cemented_broken_gain": 2 + seed,
                    "cemented_permanent": 0.1 + d}
            bad = {k: (r[k], v) for k, v in want.items() if not close(r[k], v, 1e-6)}
            check(f"seed {seed}: every column is the number built in", not bad, bad)
        small = by[(1, 300)]
        check("300 disks: compaction columns, cemented and half-rate columns empty",
              close(small["permanent"], 0.29) and all(math.isnan(v) for k, v in small.items()
                                                     if k.startswith("cemented_") or k == "halfrate_diff"), small)
        with open(tmp / "study" / compaction_study.TABLE) as f:
            stored_rows = list(csv.DictReader(f))
        check("csv: empty cells for the missing columns",
              stored_rows[3]["cemented_modulus"] == "" and stored_rows[0]["cemented_modulus"] == "9.9e+07",
              stored_rows[3]["cemented_modulus"] + " / " + stored_rows[0]["cemented_modulus"])
        check("json: the provenance", json.loads((tmp / "study" / compaction_study.PROVENANCE).read_text()) == prov)

        # the rate study: hand numbers per seed in the last bin, then mean and interval
        rates = compaction.c.read_csv(tmp / "study" / compaction_study.RATE_TABLE)
        check("rate table: the two default pairs at 100 disks, none at 300 (no second rate there)",
              [(r, o, n) for r, o, n in zip(rates["rate"], rates["other_rate"], rates["disks"])] == [(1, 0.5, 100), (1, 1.02, 100)],
              rates)
        peak = sum(loose_p(0.4, 0.01 * (s - 2)) for s in (1, 2, 3)) / 3
        # rel_median: in the bins up to ev = 0.28 (p >= 10 kPa from ev = 0.01) every seed has the same p,
        # so mean difference / mean p is exactly 0.02 (0.002), and those 28 of the 39 bins hold the median
        for i, factor, rel in ((0, lambda d: 0.02 + d, 0.02), (1, lambda d: 0.002 + d / 2, 0.002)):
            per_seed = [factor(0.01 * (s - 2)) * loose_p(0.39, 0.01 * (s - 2)) / peak for s in (1, 2, 3)]
            n, mean, lo, hi = stats.mean_interval(per_seed)
            got = {k: float(rates[k][i]) for k in ("seeds", "peak", "effect", "effect_lo", "effect_hi", "ev_at", "sign",
                                                    "seeds_same_sign", "ev_range", "rel_median")}
            want = {"seeds": 3, "peak": peak, "effect": mean, "effect_lo": lo, "effect_hi": hi, "ev_at": 0.395, "sign": 1,
                    "seeds_same_sign": sum(v > 0 for v in per_seed), "ev_range": 0.4,  # noise: 2 of 3
                    "rel_median": rel}
            check(f"rate table row {i}: the hand-computed effect, interval, bin and sign",
                  all(close(got[k], v, 1e-5) for k, v in want.items()), (got, want))
            # every other bin has no spread over the seeds (a zero-width interval at a smaller
            # value), so the widest end of the bins' intervals is the last bin's upper end
            check(f"rate table row {i}: bins_bound is the last bin's upper end",
                  close(float(rates["bins_bound"][i]), hi, 1e-5) and close(float(rates["bins_bound_ev"][i]), 0.395, 1e-9),
                  (float(rates["bins_bound"][i]), hi, float(rates["bins_bound_ev"][i])))
        halving = [float(rates[k][0]) for k in ("effect", "effect_lo", "effect_hi")]
        check("hand halving effect: about 0.019, interval below 5 %", close(halving[0], 0.019246, 1e-3) and halving[2] < 0.05,
              halving)
        check("decide_rate_effect: below, above the floor, not above the floor, no floor, straddling",
              (compaction.decide_rate_effect(0.01, 0.04, 0.1), compaction.decide_rate_effect(0.06, 0.08, 0.03),
               compaction.decide_rate_effect(0.06, 0.08, 0.07), compaction.decide_rate_effect(0.06, 0.08, None),
               compaction.decide_rate_effect(0.03, 0.07, 0.01)) == (True, False, None, None, None))

        # the report: a run folder of `dembond paper` with the stored files copied in by build_section
        src = tmp / "src"
        results = src / "experiments" / "paper" / "results"
        results.mkdir(parents=True)
        (results / compaction_study.TABLE).write_text((tmp / "study" / compaction_study.TABLE).read_text())
        (results / compaction_study.PROVENANCE).write_text(json.dumps(dict(prov, stored=True)))
        (results / compaction_study.RATE_TABLE).write_text((tmp / "study" / compaction_study.RATE_TABLE).read_text())
        check("json: the rate table's own provenance",
              json.loads((tmp / "study" / compaction_study.RATE_PROVENANCE).read_text()) == prov)
        (results / compaction_study.RATE_PROVENANCE).write_text(json.dumps(dict(prov, stored=True)))
        paper = tmp / "paper"
        write_run(paper / "compaction", compaction_rows(2))
        write_run(paper / "compaction-cemented", cemented_rows(2))
        secs = {name: make_report.build_section(str(paper / name), str(src)) for name in ("compaction", "compaction-cemented")}
        for name in secs:
            check(f"{name}: stored files copied into the run folder",
                  (paper / name / compaction_study.TABLE).is_file() and (paper / name / compaction_study.PROVENANCE).is_file())
        label = "(stored study, 2026-12-20, dembond test: experiments/paper/results/compaction-seeds.csv)"

        def study_rows(name):
            return [cl for cl in secs[name]["claims"] if label in cl["quantity"]]

        def expect(name, start, disks, n, mean, lo_hi, verdict, holds):
            found = [cl for cl in study_rows(name) if cl["quantity"].startswith(start) and f" at {disks} disks" in cl["quantity"]]
            if len(found) != 1:
                check(f"{name}: one study claim '{start}' at {disks} disks", False, [cl["quantity"] for cl in study_rows(name)])
                return
            cl = found[0]
            seeds = f"{n} seed{'s' if n != 1 else ''} at {disks} disks"
            iv = "no interval from one seed" if lo_hi is None else \
                f"95 % interval {compaction.c.fmt(lo_hi[0])} to {compaction.c.fmt(lo_hi[1])}"
            text = f"mean {compaction.c.fmt(mean)}, {iv}" + ("" if verdict is None else f": {verdict}")
            ok = seeds in cl["quantity"] and cl["ours"] == text and cl["holds"] == holds
            check(f"{name}: '{start}' at {disks} disks: {text}", ok, (cl["quantity"], cl["ours"], cl["holds"]))

        sd = 0.01
        # compaction: hand-computed n, mean, interval, verdict
        expect("compaction", "p_bond / p over the first", 100, 3, 0.9, interval(0.9, sd), "reproduced", True)
        lo, hi = interval(0.52, sd)
        check("hand interval of contact share straddles 0.5", lo < 0.5 < hi, (lo, hi))
        expect("compaction", "p_contact / p at the largest", 100, 3, 0.52, (lo, hi), "undecided at this n", None)
        expect("compaction", "εv after unloading / largest εv", 100, 3, 0.3, interval(0.3, sd), "not reproduced", False)
        expect("compaction", "tangent dp/dεv", 100, 3, 2.0, interval(2.0, sd), "reproduced", True)
        expect("compaction", "bonds broken during the run", 100, 3, 12.0, interval(12.0, 1.0), "reproduced", True)
        expect("compaction", "max |Δp| at equal εv with half", 100, 3, 0.02, interval(0.02, sd), None, None)
        rate_label = "(stored study, 2026-12-20, dembond test: experiments/paper/results/compaction-rates.csv)"
        rate = [cl for cl in secs["compaction"]["claims"] if rate_label in cl["quantity"]]
        check("compaction: two rate-study claims, the halving decided (reproduced), the noise floor shown",
              [cl["holds"] for cl in rate] == [True, None] and "1/s − at 0.5/s" in rate[0]["quantity"]
              and rate[0]["ours"].endswith(": reproduced") and "noise floor" in rate[0]["ours"]
              and "faster rate higher in 3 of 3 seeds" in rate[0]["ours"] and "noise floor" in rate[1]["paper"],
              [(cl["quantity"], cl["ours"], cl["holds"]) for cl in rate])
        # a row kept from an earlier study (its runs gone) is labelled with that study's date and version
        kept_json = paper / "compaction" / compaction_study.RATE_PROVENANCE
        kept_json.write_text(json.dumps(dict(prov, stored=True, kept_rows={
            "pairs": ["1:1.02"], "from": {"started": "2026-12-01T00:00:00Z", "version": "dembond old"}})))
        relabelled = compaction.rate_claims(paper / "compaction")
        check("a kept row is labelled with the earlier study, the others with the table's",
              "(stored study, 2026-12-01, dembond old: experiments/paper/results/compaction-rates.csv, a row kept from "
              "an earlier study)" in relabelled[1]["quantity"] and rate_label in relabelled[0]["quantity"],
              [cl["quantity"] for cl in relabelled])
        check("compaction-cemented: no rate-study claim",
              not [cl for cl in secs["compaction-cemented"]["claims"] if "compaction-rates" in cl["quantity"]])
        expect("compaction", "εv after unloading / largest εv", 300, 1, 0.29, None, "undecided at this n", None)
        check("compaction: no half-rate study claim at 300 disks (its column is empty)",
              not [cl for cl in study_rows("compaction") if "half" in cl["quantity"] and "300" in cl["quantity"]])
        # compaction-cemented
        expect("compaction-cemented", "bonds per disk", 100, 3, 4.0, interval(4.0, 0.04), None, None)
        expect("compaction-cemented", "p_bond / p over the first", 100, 3, 0.6, interval(0.6, sd), "reproduced", True)
        expect("compaction-cemented", "p at the first bond break", 100, 3, 201.0, interval(201.0, 2.0), "reproduced", True)
        expect("compaction-cemented", "initial modulus", 100, 3, 100.0, interval(100.0, 1.0), "reproduced", True)
        expect("compaction-cemented", "bonds broken during the run", 100, 3, 4.0, interval(4.0, 1.0), "reproduced", True)
        expect("compaction-cemented", "εv after unloading", 100, 3, 0.1, interval(0.1, sd), None, None)
        check("compaction-cemented: no study claim at 300 disks (its columns are empty)",
              not [cl for cl in study_rows("compaction-cemented") if "300 disks" in cl["quantity"]])
        # the study's verdicts count: the not-reproduced permanent strain makes the section partly reproduced
        check("compaction: the study counts in the verdict (one not reproduced)",
              secs["compaction"]["verdict"] == compaction.c.PARTLY, secs["compaction"]["verdict"])
        check("compaction: the study table is shown", any(compaction_study.TABLE in str(t) for t in secs["compaction"]["tables"]),
              secs["compaction"]["tables"][:1])
        check("stats.decide_below", (stats.decide_below(0.01, 0.04, 0.05), stats.decide_below(0.06, 0.07, 0.05),
                                     stats.decide_below(0.04, 0.06, 0.05)) == (True, False, None))
        check("the summary has the claims", "not reproduced" in (tmp / "study" / "summary.md").read_text())
    return checks.finish()


if __name__ == "__main__":
    sys.exit(main())
