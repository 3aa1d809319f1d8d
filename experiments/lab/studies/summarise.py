#!/usr/bin/python3
"""The laboratory's studies (docs/lab.md): each runs the shipped test and its variants (the
TOML files of its folder here) on the suite's own samples with one `dembond lab`, and this
script gathers their properties per seed into experiments/lab/results/STUDY.json:

    dembond lab experiments/lab/TEST.toml experiments/lab/studies/STUDY/*.toml --out OUT
    /usr/bin/python3 experiments/lab/studies/summarise.py STUDY OUT

The shipped test's rows must be those of the stored card (experiments/lab/results/): the
study then runs on the same samples with the same engine, and tests/report/test_lab_doc.py
keeps checking it. Studies:

- ucs-width: the unconfined test 20-60.5 mm wide. A cut side is softer than the body (its
  grains keep bonds on one side only), so a strip of width w reads E(w) = E_inf (1 - d / w),
  d the soft skin of both sides: the least-squares line of E50 against 1/w gives E_inf, the
  modulus of a specimen without sides, compared with the periodic cell's E50 at sigma3 = 0.
- brazilian-bearing: the Brazilian test with unbreakable layers under the flats and through a
  cushion: where the first breaks lie, and the strength.
- ucs-rate: the unconfined test at half its loading rate: the change of UCS and E50.
- mechanisms: the whole suite on material cards that switch a mechanism on (the cards of its
  folder, each run as `dembond lab --material experiments/lab/studies/mechanisms/CARD.toml
  --out OUT/CARD`): the card's properties with their intervals beside the shipped cement's.
"""

from __future__ import annotations

import json
import statistics
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
RESULTS = REPO / "experiments" / "lab" / "results"


def width_fit(rows: list[dict], card: dict) -> dict:
    x = [1.0 / r["width"] for r in rows]
    y = [r["E50_mean"] for r in rows]
    mx, my = statistics.fmean(x), statistics.fmean(y)
    slope = sum((u - mx) * (v - my) for u, v in zip(x, y)) / sum((u - mx) ** 2 for u in x)
    e_inf = my - slope * mx
    shipped = next(r for r in rows if r["test"] == "ucs")
    return {"E50_no_sides": e_inf, "soft_skin": -slope / e_inf, "periodic_E50": card["periodic_E50"],
            "E50_no_sides_over_periodic": e_inf / card["periodic_E50"],
            "E50_shipped_over_periodic": shipped["E50_mean"] / card["periodic_E50"]}


def rate_change(rows: list[dict], _: dict) -> dict:
    full, half = rows
    return {f"{k}_halfrate_over_shipped": half[f"{k}_mean"] / full[f"{k}_mean"] for k in ("ucs", "E50")}


# study -> the shipped test and its key compared with the stored card, the tests with what
# sets each apart, the properties gathered, and what is computed from them
STUDIES = {
    "ucs-width": {"shipped": ("ucs", "E50"), "keys": ("E50", "nu", "ucs"), "derive": width_fit,
                  "tests": {"ucs-w20": {"width": 20e-3}, "ucs-w30": {"width": 30e-3}, "ucs-w45": {"width": 45e-3},
                            "ucs": {"width": 60.5e-3}}},
    "brazilian-bearing": {"shipped": ("brazilian", "tensile_strength"),
                          "keys": ("tensile_strength", "split_median_offset", "split_at_centre"), "derive": None,
                          "tests": {"brazilian": {"loading": "flat platens (the shipped test)"},
                                    "brazilian-bonded-bearing": {"loading": "unbreakable layers 2 mm under the flats"},
                                    "brazilian-cushion": {"loading": "cushion: disk-platen kn a tenth of the grains'"}}},
    "ucs-rate": {"shipped": ("ucs", "ucs"), "keys": ("ucs", "E50"), "derive": rate_change,
                 "tests": {"ucs": {"strain_rate": 0.1}, "ucs-halfrate": {"strain_rate": 0.05}}},
}


CARD_KEYS = ("ucs", "tensile_strength", "brazilian_tensile_strength", "ucs_over_tensile", "friction_angle_deg",
             "hoek_brown_mi", "E50", "nu")
# card -> what it switches on (the shipped cement's row is the stored card itself)
MECHANISM_CARDS = {"rolling-0.3": "rolling resistance, μr = 0.3", "face-0.5": "cement face, μf = 0.5",
                   "rolling-0.3-face-0.5": "both: μr = 0.3, μf = 0.5",
                   "crack-0.5": "closed-crack friction, μc = 0.5", "crack-1.0": "closed-crack friction, μc = 1.0",
                   "rolling-0.3-face-0.5-crack-1.0": "all three: μr = 0.3, μf = 0.5, μc = 1.0"}


def mechanisms(out: Path) -> int:
    card = json.loads((RESULTS / "lab.json").read_text())
    rows = [{"test": "lab", "mechanism": "none (the shipped cement)", **{k: card[k] for k in CARD_KEYS},
             "ci95": {k: card["ci95"].get(k) for k in CARD_KEYS}}]
    for name, what in MECHANISM_CARDS.items():
        c = json.loads((out / name / "lab.json").read_text())
        rows.append({"test": name, "mechanism": what, **{k: c[k] for k in CARD_KEYS}, "ci95": {k: c["ci95"].get(k) for k in CARD_KEYS}})
    result = {"study": "mechanisms",
              "command": "dembond lab --material experiments/lab/studies/mechanisms/CARD.toml --out OUT/CARD",
              "seeds": card["seeds"], "shipped": {"test": "lab", "key": "ucs", "card": True}, "rows": rows}
    (RESULTS / "mechanisms.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {RESULTS / 'mechanisms.json'}")
    return 0


def main(name: str, out: Path) -> int:
    if name == "mechanisms":
        return mechanisms(out)
    study = STUDIES[name]
    card = json.loads((RESULTS / "lab.json").read_text())
    seeds = card["seeds"]
    rows = []
    for test, what in study["tests"].items():
        props = [json.loads((out / f"seed-{s}" / test / "properties.json").read_text()) for s in seeds]
        row = {"test": test, **what, **{k: [p[k] for p in props] for k in study["keys"]}}
        row.update({f"{k}_mean": statistics.fmean(row[k]) for k in study["keys"] if not isinstance(row[k][0], bool)})
        rows.append(row)
    test, key = study["shipped"]
    stored = [json.loads((RESULTS / f"seed-{s}" / f"{test}.json").read_text())[key] for s in seeds]
    if next(r for r in rows if r["test"] == test)[key] != stored:
        print(f"the shipped {test} test differs from the stored card's: refresh experiments/lab/results first", file=sys.stderr)
        return 1
    result = {"study": name, "command": f"dembond lab experiments/lab/{test}.toml experiments/lab/studies/{name}/*.toml",
              "seeds": seeds, "shipped": {"test": test, "key": key}, "rows": rows}
    if study["derive"]:
        result.update(study["derive"](rows, card))
    (RESULTS / f"{name}.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {RESULTS / f'{name}.json'}")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in [*STUDIES, "mechanisms"]:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1], Path(sys.argv[2])))
