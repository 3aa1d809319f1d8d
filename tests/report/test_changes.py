#!/usr/bin/python3
"""Test of "what changed since the stored report": the comparison of two claims records
(report/dembond_report/changes.py) on hand-made records with each kind of change, the section
of the page that shows it (make_report.changes_html), and make_report.py itself on two fixture
run folders: claims.json written, then compared with a stored copy changed by hand.

    /usr/bin/python3 tests/report/test_changes.py

Prints one line per check and exits non-zero if one fails.
"""

from __future__ import annotations

import copy
import html.parser
import json
import math
import re
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT / "report"))

import make_fixtures  # noqa: E402
import checks  # noqa: E402
import make_report  # noqa: E402
from checks import check  # noqa: E402
from dembond_report import changes  # noqa: E402



def claim(quantity, ours, holds, value=None, paper="p"):
    return {"quantity": quantity, "ours": ours, "value": value, "paper": paper, "holds": holds}


def record(experiments, version="dembond 0.1.0 (commit aaa)", date="2026-12-20T10:00:00Z"):
    return {"format": changes.FORMAT, "version": version, "date": date, "experiments": experiments}


OLD = record({
    "bond-rate": {"verdict": "reproduced", "claims": [
        claim("peak grows with the rate", "yes", True),
        claim("peak at the lowest rate / quasi-static", "1", True, value=1.0),     # moves by 5e-7: no change
        claim("residual force", "0.5", True, value=0.5),                            # moves by 2e-6: a change
        claim("gone next time", "3", None, value=3.0)]},
    "bond-cycle": {"verdict": "reproduced", "claims": [
        claim("unloading secant ratio", "1", True, value=1.0),                     # holds True -> False
        claim("mean over seeds", "mean 1.29, 95 % interval 1.1 to 1.48: reproduced", True),
        claim("words", "mean 1.2, 95 % interval 1.1 to 1.3: reproduced", None),
        claim("twice judged", "1.25", True, value=1.25, paper="> 1"),
        claim("twice judged", "1.25", True, value=1.25, paper="1.25 +- 0.1")]},
    "compaction": {"verdict": "reproduced", "claims": [claim("p at the end", "2e+04", True, value=2e4)]},
    "wave-soft": {"verdict": "partly", "claims": [claim("front speed", "500", True, value=500.0)]},
    "shear-nc": {"verdict": "reproduced", "claims": [claim("contracts", "yes", True)]},
    "wave-gone": {"verdict": "reproduced", "claims": []},
})

NEW = record({
    "bond-rate": {"verdict": "reproduced", "claims": [
        claim("peak grows with the rate", "yes", True),
        claim("peak at the lowest rate / quasi-static", "1", True, value=1.0 + 5e-7),
        claim("residual force", "0.5", True, value=0.5 * (1 + 2e-6)),
        claim("new here", "7", True, value=7.0)]},
    "bond-cycle": {"verdict": "partly", "claims": [
        claim("unloading secant ratio", "1.2", False, value=1.2),
        claim("mean over seeds", "mean 1.3, 95 % interval 1.1 to 1.48: reproduced", True),
        claim("words", "mean 1.2, 95 % interval 1.1 to 1.3: undecided at this n", None),
        claim("twice judged", "1.25", True, value=1.25, paper="> 1"),
        claim("twice judged", "1.4", False, value=1.4, paper="1.25 +- 0.1")]},
    "compaction": {"verdict": "failed", "claims": []},
    "wave-soft": {"verdict": "not run", "claims": []},
    "shear-nc": {"verdict": "reproduced", "claims": [claim("contracts", "yes", True)]},
    "wave-new": {"verdict": "reproduced", "claims": [claim("x", "1", True, value=1.0)]},
}, version="dembond 0.1.0 (commit bbb)", date="2026-12-21T10:00:00Z")


def row(kind, experiment, quantity, before, after, paper="p"):
    return {"kind": kind, "experiment": experiment, "quantity": quantity,
            "paper": paper if quantity is not None else None, "before": before, "after": after}


def diff_checks():
    rows = changes.diff(OLD, NEW)
    plain = [{k: v for k, v in r.items() if k not in ("change", "values")} for r in rows]
    expected = [
        row("number", "bond-rate", "residual force", "0.5", "0.5"),
        row("appeared", "bond-rate", "new here", None, "7"),
        row("disappeared", "bond-rate", "gone next time", "3", None),
        row("verdict", "bond-cycle", None, "reproduced", "partly"),
        row("holds", "bond-cycle", "unloading secant ratio", True, False),
        row("number", "bond-cycle", "unloading secant ratio", "1", "1.2"),
        row("number", "bond-cycle", "mean over seeds", "mean 1.29, 95 % interval 1.1 to 1.48: reproduced",
            "mean 1.3, 95 % interval 1.1 to 1.48: reproduced"),
        row("text", "bond-cycle", "words", "mean 1.2, 95 % interval 1.1 to 1.3: reproduced",
            "mean 1.2, 95 % interval 1.1 to 1.3: undecided at this n"),
        row("holds", "bond-cycle", "twice judged", True, False, paper="1.25 +- 0.1"),
        row("number", "bond-cycle", "twice judged", "1.25", "1.4", paper="1.25 +- 0.1"),
        row("verdict", "compaction", None, "reproduced", "failed"),
        row("verdict", "wave-soft", None, "partly", "not run"),
        row("verdict", "wave-new", None, "not run", "reproduced"),
        row("verdict", "wave-gone", None, "reproduced", "not run"),
    ]
    check("every kind of change, in the new report's order, the old report's own experiments last",
          plain == expected, "\n".join(map(str, plain)))
    by = {(r["experiment"], r["quantity"], r["paper"]): r.get("change") for r in rows if r["kind"] == "number"}
    check("the unrounded value decides, not the shown text: 2e-6 relative counts, 5e-7 does not",
          abs(by.get(("bond-rate", "residual force", "p"), 0.0) - 2e-6) < 1e-9
          and ("bond-rate", "peak at the lowest rate / quasi-static", "p") not in by, by)
    values = {r["quantity"]: r.get("values") for r in rows if r["kind"] == "number"}
    check("the unrounded values compared are given; none for numbers read from a text",
          values["residual force"] == [0.5, 0.5 * (1 + 2e-6)] and values["mean over seeds"] is None, values)
    check("numbers in the shown text compared one by one: 1.29 -> 1.3 is (1.3 - 1.29) / 1.3",
          abs(by.get(("bond-cycle", "mean over seeds", "p"), 0.0) - 0.01 / 1.3) < 1e-12, by)
    check("same record: nothing changed", changes.diff(OLD, copy.deepcopy(OLD)) == [])
    check("a claim's key holds its criterion: the '> 1' twin is unchanged",
          ("bond-cycle", "twice judged", "> 1") not in by)
    # reordered claims are the same claims
    shuffled = copy.deepcopy(OLD)
    shuffled["experiments"]["bond-rate"]["claims"].reverse()
    check("claims in another order: nothing changed", changes.diff(OLD, shuffled) == [])
    tight = changes.diff(OLD, NEW, tol=1e-7)
    check("a tighter tolerance catches the 5e-7 move", any(r["quantity"] == "peak at the lowest rate / quasi-static"
                                                          for r in tight))
    check("relative change: equal, both 0, one not finite",
          changes.relative_change(2.0, 2.0) == 0.0 and changes.relative_change(0.0, 0.0) == 0.0
          and changes.relative_change(1.0, math.inf) == math.inf and changes.relative_change(-1.0, 1.0) == 2.0)
    check("numbers of a text: the unrounded value stands for its one number, not for several",
          changes.numbers_of({"ours": "0.11", "value": 0.1098}) == ([0.1098], "#")
          and changes.numbers_of({"ours": "1.1 to 1.3", "value": 5.0}) == ([1.1, 1.3], "# to #")
          and changes.numbers_of({"ours": "–", "value": None}) == ([], "–")
          and changes.numbers_of({"ours": "3.1e+04"}) == ([31000.0], "#"))
    a = record({"x": {"verdict": "reproduced", "claims": [claim("q", "–", None)]}})
    b = record({"x": {"verdict": "reproduced", "claims": [claim("q", "0.5", None, value=0.5)]}})
    check("no number -> a number: a change of the shown value", [r["kind"] for r in changes.diff(a, b)] == ["text"])


class Changes(html.parser.HTMLParser):
    """The div#changes of a page: its data-changes, its text, and its rows' data-kind (`kinds`)
    and (data-kind, data-experiment) (`rows`)."""

    def __init__(self):
        super().__init__()
        self.count, self.text, self.kinds, self.rows, self._in = None, "", [], [], 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "div" and a.get("id") == "changes":
            self.count, self._in = a.get("data-changes"), 1
        elif self._in:
            self._in += tag == "div"
            if tag == "tr" and "data-kind" in a:
                self.kinds.append(a["data-kind"])
                self.rows.append((a["data-kind"], a.get("data-experiment")))

    def handle_endtag(self, tag):
        if self._in and tag == "div":
            self._in -= 1

    def handle_data(self, data):
        if self._in:
            self.text += data


def parse(text: str) -> Changes:
    p = Changes()
    p.feed(text)
    return p


def html_checks():
    shown = "experiments/paper/results/report-claims.json"
    none = parse(make_report.changes_html(None, "No stored report was found (x): there is nothing to compare with.", [], shown))
    check("no baseline: the section says so", none.count == "none" and "No stored report was found" in none.text, none.text)
    same = parse(make_report.changes_html(OLD, None, [], shown))
    check("no change: 'Nothing changed', the stored report's date and version, the tolerance",
          same.count == "0" and "Nothing changed" in same.text and "2026-12-20T10:00:00Z, dembond 0.1.0 (commit aaa)" in same.text
          and "relative 1e-06" in same.text and not same.kinds, same.text)
    rows = changes.diff(OLD, NEW)
    page = parse(make_report.changes_html(OLD, None, rows, shown))
    listed = [(r["kind"], r["experiment"]) for r in rows if not (r["kind"] == "verdict" and r["after"] == "not run")]
    check("changes: one table row per change, experiments not run now in one line",
          page.count == str(len(rows)) and page.rows == listed
          and "Not run in this report, so not compared: wave-soft, wave-gone." in page.text, page.text)
    check("changes: the number's relative change and the unrounded numbers are shown",
          "number (by 2e-06 relative)" in page.text and "0.500001" in page.text,
          page.text)
    check("changes: the criterion of a twin claim is shown", "paper: 1.25 +- 0.1" in page.text)


def report_checks(tmp: Path):
    """make_report.py on two fixture run folders: claims.json, then compared with stored copies."""
    out, source = tmp / "out", tmp / "source"
    make_fixtures.bond_rate(out)
    make_fixtures.bond_cycle(out)
    make_fixtures.write_scenarios(source, ["bond-rate", "bond-cycle"])

    def report(*extra):
        proc = subprocess.run([sys.executable, str(ROOT / "report" / "make_report.py"), str(out), "--source-dir",
                               str(source), "--jobs", "1", "--dembond-version", "dembond test (commit ccc)", *extra],
                              capture_output=True, text=True, timeout=300)
        check(f"make_report.py {' '.join(extra) or '(no --baseline)'} exits 0", proc.returncode == 0, proc.stderr[-1500:])
        return (out / "index.html").read_text(encoding="utf-8")

    text = report()
    path = out / "claims.json"
    check("claims.json written", path.is_file())
    if not path.is_file():
        return
    raw = path.read_text(encoding="utf-8")
    rec = json.loads(raw)
    verdicts = dict(re.findall(r'<section id="([^"]+)" data-verdict="([^"]+)"', text))
    check("claims.json: the version given and a UTC date",
          rec["version"] == "dembond test (commit ccc)" and re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", rec["date"]),
          rec["version"] + " " + rec["date"])
    check("claims.json: every experiment of the page with the page's verdict",
          {n: x["verdict"] for n, x in rec["experiments"].items()} == verdicts, str(verdicts))
    cycle = rec["experiments"]["bond-cycle"]["claims"]
    check("claims.json: bond-cycle's claims, shown and unrounded",
          len(cycle) >= 3 and all(set(cl) == {"quantity", "ours", "value", "paper", "holds"} for cl in cycle)
          and any(isinstance(cl["value"], float) and cl["ours"] == make_report.c.fmt(cl["value"]) for cl in cycle), cycle)
    check("claims.json: no absolute path (no folder of this run in it)", str(tmp) not in raw and str(ROOT) not in raw)
    page = parse(text)
    check("no stored report under the source folder: the section says so",
          page.count == "none" and "experiments/paper/results/report-claims.json" in page.text, page.text)

    stored = tmp / "stored.json"
    stored.write_text(raw, encoding="utf-8")
    page = parse(report("--baseline", str(stored)))
    check("compared with itself: nothing changed", page.count == "0" and "Nothing changed" in page.text, page.text)
    check("claims.json the same the second time, but for its date",
          {**json.loads(path.read_text()), "date": None} == {**rec, "date": None})

    # the stored copy changed by hand: a number of bond-cycle by 1e-3, bond-rate's verdict and
    # the holds of its first claim, one claim of bond-rate dropped
    old = copy.deepcopy(rec)
    numbered = next(cl for cl in old["experiments"]["bond-cycle"]["claims"] if isinstance(cl["value"], float))
    numbered["value"] *= 1.001
    first = old["experiments"]["bond-rate"]["claims"][0]
    first["holds"] = not first["holds"] if first["holds"] is not None else True
    old["experiments"]["bond-rate"]["verdict"] = "partly"
    dropped = old["experiments"]["bond-rate"]["claims"].pop()
    old["version"], old["date"] = "dembond old (commit ddd)", "2026-12-01T00:00:00Z"
    stored.write_text(json.dumps(old), encoding="utf-8")
    page = parse(report("--baseline", str(stored)))
    check("changed by hand: verdict, holds, a new claim (the dropped one), a number",
          page.kinds == ["verdict", "holds", "appeared", "number"], page.kinds)
    check("changed by hand: the stored report's date and version in the heading, the claims named",
          "(2026-12-01T00:00:00Z, dembond old (commit ddd))" in page.text and dropped["quantity"] in page.text
          and numbered["quantity"] in page.text and "stored.json" in page.text, page.text)
    stored.write_text('{"format": 99}', encoding="utf-8")
    page = parse(report("--baseline", str(stored)))
    check("a record of another format is not compared", page.count == "none" and "format 1" in page.text, page.text)


def main() -> int:
    diff_checks()
    html_checks()
    with tempfile.TemporaryDirectory(prefix="dembond-changes-") as tmp:
        report_checks(Path(tmp))
    return checks.finish()


if __name__ == "__main__":
    sys.exit(main())
