#!/usr/bin/python3
"""Test of how the report shows the stored wave-dispersion study (wave.dispersion_study_claims,
the stiff experiments' claims), on a hand-made study table whose every number is known, and of
the docs' numbers against the stored study (docs/waves.md §4, experiments/paper/results/
wave-dispersion.csv).

    /usr/bin/python3 tests/report/test_wave_dispersion.py

The hand-made table: case "wave-stiff" over seeds 1, 2, 3 with incident_ratio 1.1, 1.2, 1.3
(mean 1.2, Student's t interval 1.2 -+ 4.303 x 0.1 / sqrt(3) = 0.952 to 1.448: undecided at this
n) and incident_5_2 1.5 for every seed (interval of zero width: reproduced); its short-window case
with report_ratio 2, 2.2, 2.4 (reproduced); in the groups that vary one thing, a damping case with
report ratios 0.3, 0.3, 0.3 and a disorder case with 0.5, 0.6, 0.7 (largest mean 0.6), a stiff case
with a 50 us record (report ratio 5: left out, as is the reference row's 9, which varies nothing)
and a soft case (report ratio 4: not a stiff case). Prints one line per check and exits non-zero
if one fails.
"""

from __future__ import annotations

import csv
import json
import math
import re
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(ROOT / "report"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import checks  # noqa: E402
import make_fixtures  # noqa: E402
from checks import check  # noqa: E402
from dembond_report import common, wave  # noqa: E402

KEYS = ("group", "case", "seed", "report_ratio", "incident_ratio", "incident_5_2", "rise2_us", "rise6_us",
        "report_rise2_us", "t_top_us", "window_us", "note")


# the study's columns in docs/waves.md's table, in its order
COLUMNS = ("report_ratio", "incident_ratio", "incident_5_2", "rise2_us", "rise6_us", "report_rise2_us")


def row(group, case, seed, report, incident=1.0, five=1.0, window=100.0):
    return {"group": group, "case": case, "seed": seed, "report_ratio": report, "incident_ratio": incident,
            "incident_5_2": five, "rise2_us": 3.0, "rise6_us": 3.6, "report_rise2_us": 34.0, "t_top_us": 15.0,
            "window_us": window, "note": ""}


def study_rows():
    rows = [row("reference", "wave-stiff", s, 9.0, incident=1.0 + 0.1 * s, five=1.5) for s in (1, 2, 3)]
    rows += [row("window", f"wave-stiff, {wave.SHORT_WINDOW}", s, 1.8 + 0.2 * s, window=25.8) for s in (1, 2, 3)]
    rows += [row("window", "wave-stiff, window 50 us", s, 5.0, window=50.0) for s in (1, 2, 3)]
    rows += [row("damping", "wave-stiff, viscous damping 0.1", s, 0.3) for s in (1, 2, 3)]
    rows += [row("disorder", "wave-stiff, deposit x", s, 0.4 + 0.1 * s) for s in (1, 2, 3)]
    rows += [row("damping", "wave-soft, viscous damping 0.1", s, 4.0) for s in (1, 2, 3)]
    return rows


def write_study(folder: Path, rows, stored=True):
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / wave.DISPERSION_STUDY, "w", newline="") as f:
        w = csv.DictWriter(f, KEYS, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    (folder / wave.DISPERSION_FILES[1]).write_text(json.dumps(
        {"command": "x", "version": "dembond 0.1.0, commit abc1234", "started": "2026-12-25T10:00:00Z",
         "stored": stored}))


def hand_made(tmp: Path):
    run = tmp / "wave-stiff"
    write_study(run, study_rows())
    cl = wave.dispersion_study_claims(run)
    check("four study claims: incident 6/2, incident 5/2, short window, largest over the varied cases",
          len(cl) == 4, [x["quantity"] for x in cl])
    if len(cl) != 4:
        return
    check("all outside the verdict", all(x["holds"] is None for x in cl), [x["holds"] for x in cl])
    check("the source named: the stored study, its date and version",
          all("stored study, 2026-12-25, dembond 0.1.0, commit abc1234: experiments/paper/results/"
              "wave-dispersion.csv" in x["quantity"] for x in cl), cl[0]["quantity"])
    lo, hi = 1.2 - 4.303 * 0.1 / math.sqrt(3), 1.2 + 4.303 * 0.1 / math.sqrt(3)
    check("incident 6/2: mean 1.2 over 3 seeds, Student's interval, undecided",
          cl[0]["ours"] == f"mean 1.2, 95 % interval {common.fmt(lo)} to {common.fmt(hi)}: undecided at this n"
          and "3 seeds" in cl[0]["quantity"], cl[0]["ours"])
    check("incident 5/2: 1.5 on every seed, reproduced", cl[1]["ours"].startswith("mean 1.5")
          and cl[1]["ours"].endswith(": reproduced"), cl[1]["ours"])
    check("short window: the report's ratio 2.2, reproduced", cl[2]["ours"].startswith("mean 2.2")
          and cl[2]["ours"].endswith(": reproduced"), cl[2]["ours"])
    check("largest over the varied stiff cases with the 100 us record: 0.6, the disorder case, of 2",
          cl[3]["ours"] == "0.6 (wave-stiff, deposit x)" and "2 stiff cases" in cl[3]["quantity"], cl[3])
    check("every claim compares with > 1", all(x["paper"] == wave.DISPERSES for x in cl))

    # another experiment's folder: only the cases named for it (none here) and the largest
    other = tmp / "wave-stiff-stress"
    write_study(other, study_rows(), stored=False)
    cl = wave.dispersion_study_claims(other)
    check("a run whose cases the study lacks: only the largest over the varied cases",
          len(cl) == 1 and cl[0]["ours"].startswith("0.6"), [x["quantity"] for x in cl])
    check("a study not stored: named as this run's", bool(cl) and "this run's study" in cl[0]["quantity"],
          cl[0]["quantity"] if cl else "")
    check("no study in the folder: no claims", wave.dispersion_study_claims(tmp / "none") == [])


def in_the_claims(tmp: Path):
    """The stiff experiment's claims with the study beside the report's rise-time ratio, and the
    verdict that of the claims without it."""
    root = tmp / "paper"
    make_fixtures.waves(root, make_fixtures.np.random.default_rng(3))
    run = root / "wave-stiff"
    before = wave.claims(run)
    write_study(run, study_rows())
    after = wave.claims(run)
    names = [x["quantity"] for x in after]
    deciding = f"rise time region 6 / region 2, {wave.INCIDENT}"
    whole = f"rise time region 6 / region 2, {wave.WHOLE_RECORD}"
    rise = names.index(deciding) if deciding in names else -1
    check("wave-stiff: the incident ratio, then the whole-record one, then the study's four claims",
          rise >= 0 and names[rise + 1] == whole
          and all(n.startswith("wave-dispersion study") for n in names[rise + 2:rise + 6]), names)
    check("wave-stiff: the verdict and its reason unchanged by the study",
          common.judge(before) == common.judge(after) and common.reason(before) == common.reason(after),
          (common.reason(before), common.reason(after)))
    poly = root / "wave-stiff-poly"
    write_study(poly, study_rows())
    check("wave-stiff-poly: the speed on both deposits still the last claim",
          wave.claims(poly)[-1]["quantity"].startswith("wave speed stiff / soft: polydisperse"))


def ramp(time, start, end, level):
    """0 before `start`, `level` after `end`, linear between."""
    return level * common.np.clip((time - start) / (end - start), 0.0, 1.0)


def front_and_reflection(tmp: Path):
    """A hand-made record (boundary speed 1 m/s, 0-100 us by 0.1 us): region 2's incident front
    rises linearly from 0 at 5 us to 1 m/s at 10 us, and a larger reflected pulse takes it to
    2 m/s from 40 to 45 us (back to 1 by 50 us); region 6's front rises from 0 at 20 us to 1 m/s
    at 30 us, with no reflection; regions 1, 3, 4, 5 step up in between. Incident rise times
    (10 -> 90 % of 1 m/s): region 2 5.5 -> 9.5 us = 4 us, region 6 21 -> 29 us = 8 us, ratio 2
    (the signal disperses). The whole-record one of region 2 runs from 5.5 us to 90 % of its
    2 m/s peak, 1.8 m/s at 44 us: 38.5 us, so its ratio 8 / 38.5 = 0.208 reads the reflection."""
    np = common.np
    time = np.round(np.arange(0.0, 100.05, 0.1), 6) * 1e-6
    us = 1e-6
    cols = {"time": time,
            "vy_region_1": -ramp(time, 0.0, 1 * us, 1.0),
            "vy_region_2": -(ramp(time, 5 * us, 10 * us, 1.0) + ramp(time, 40 * us, 45 * us, 1.0)
                             - ramp(time, 45 * us, 50 * us, 1.0)),
            "vy_region_3": -ramp(time, 9 * us, 15 * us, 1.0),
            "vy_region_4": -ramp(time, 12 * us, 20 * us, 1.0),
            "vy_region_5": -ramp(time, 16 * us, 25 * us, 1.0),
            "vy_region_6": -ramp(time, 20 * us, 30 * us, 1.0)}
    t = {k: np.asarray(v, dtype=float) for k, v in cols.items()}
    near = lambda a, b: a is not None and abs(a - b) < 1e-9  # noqa: E731
    i2 = wave.incident_rise_time(t, t["vy_region_2"], 5.5 * us, 1.0)
    i6 = wave.incident_rise_time(t, t["vy_region_6"], 21 * us, 1.0)
    check("incident rise time, region 2: 4 us (the reflected pulse ignored)", near(i2, 4 * us), i2)
    check("incident rise time, region 6: 8 us", near(i6, 8 * us), i6)
    w2 = wave.rise_time(t, t["vy_region_2"], 5.5 * us)
    check("whole-record rise time, region 2: 38.5 us (to 90 % of the reflected peak)", near(w2, 38.5 * us), w2)
    check("incident rise time None where |vy| never reaches 90 % of the boundary speed",
          wave.incident_rise_time(t, 0.85 * t["vy_region_6"], 21 * us, 1.0) is None
          and wave.incident_rise_time(t, t["vy_region_6"], None, 1.0) is None)

    run = tmp / "front-and-reflection" / "wave-soft"
    make_fixtures.write_columns(run / "series.csv", cols)
    bands = [{"name": f"region_{k}", "xmin": 0.0, "xmax": 0.04, "ymin": 0.01 * (k - 1), "ymax": 0.01 * k}
             for k in range(1, 7)]
    make_fixtures.write_summary(run, "wave-soft", regions=bands, boundary_velocity=[0.0, -1.0])
    cl = {x["quantity"]: x for x in wave.claims(run)}
    deciding = cl.get(f"rise time region 6 / region 2, {wave.INCIDENT}")
    whole = cl.get(f"rise time region 6 / region 2, {wave.WHOLE_RECORD}")
    check("the report decides on the incident front: 2, > 1, holds",
          deciding is not None and abs(deciding["ours"] - 2.0) < 1e-9 and deciding["holds"] is True, deciding)
    check("the whole-record ratio shown beside it, 0.208, outside the verdict",
          whole is not None and abs(whole["ours"] - 8 / 38.5) < 1e-9 and whole["holds"] is None, whole)
    check("the old measure alone would have failed the claim", whole is not None and whole["ours"] < 1.0)


def stored_study_and_docs():
    """docs/waves.md's numbers of the study are those of the stored table."""
    path = ROOT / "experiments" / "paper" / "results" / wave.DISPERSION_STUDY
    check("the stored study is in experiments/paper/results/", path.is_file(), str(path))
    if not path.is_file():
        return
    t = common.read_csv(path, ("case", "report_ratio", "incident_ratio"))
    prov = json.loads(path.with_suffix(".json").read_text())
    check("its provenance says stored, with command, version and date",
          prov.get("stored") is True and all(prov.get(k) for k in ("command", "version", "started")), prov)

    def mean(case, column):
        m = t["case"] == case
        return float(common.np.mean(t[column][m])) if m.any() else math.nan

    doc = (ROOT / "docs" / "waves.md").read_text()
    # the docs' table of the study, means over the seeds: | `case` | report 6/2 | incident 6/2 |
    # incident 5/2 | incident rise, region 2 | region 6 | report's rise, region 2 |
    number = r" ([0-9.]+) \|"
    rows = re.findall(r"^\| `([^`]+)` \|" + number * len(COLUMNS) + "$", doc, re.M)
    cases = set(t["case"].tolist())
    check("docs/waves.md's study table has every case of the stored study",
          {r[0] for r in rows} == cases, sorted(cases ^ {r[0] for r in rows}))
    wrong = []
    for case, *numbers in rows:
        for column, text in zip(COLUMNS, numbers):
            value = mean(case, column)
            if not (math.isfinite(value) and f"{value:.3g}" == f"{float(text):.3g}"):
                wrong.append(f"{case} {column}: docs {text}, study {value:.4g}")
    check("docs/waves.md's study table is the stored study's (means to 3 digits)", not wrong, "; ".join(wrong))


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        hand_made(Path(tmp))
        in_the_claims(Path(tmp))
        front_and_reflection(Path(tmp))
    stored_study_and_docs()
    return checks.finish()


if __name__ == "__main__":
    sys.exit(main())
