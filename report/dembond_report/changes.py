"""What changed between two reports of `dembond paper`: their claims records compared.

A claims record is what make_report.py writes to DIR/claims.json (report/README.md):

    {"format": 1, "version": "dembond ...", "date": "2026-12-20T14:30:00Z",
     "experiments": {NAME: {"verdict": "reproduced", "reason": "all 4 decided claims hold", "claims": [
         {"quantity": ..., "ours": "1.25", "value": 1.2493..., "paper": ..., "holds": true}, ...]}}}

`ours` is the number as the page shows it, `value` the number behind it (null when `ours` is no
single number); `reason` (absent in older records) follows from the claims and is not compared.
`diff(old, new)` is a pure function of two such records and returns one row per change, in the
new report's order (experiments the new one lacks last):

    {"kind", "experiment", "quantity", "paper", "before", "after"}

("before", "after": the verdicts, the holds or the shown `ours`; a "number" row adds "change",
the largest relative change of its numbers, and "values" [before, after] when the unrounded
values were compared), with kind
  "verdict"      the experiment's verdict changed (quantity None);
  "appeared"     a claim the old report did not have (before None);
  "disappeared"  a claim the new report does not have (after None);
  "holds"        the claim's holds changed (True, False, None: not decided);
  "number"       a number of `ours` changed by more than REL_TOL (relative);
  "text"         `ours` changed in what is not a number (its words, or how many numbers it has).

A claim is known by its experiment, its quantity text and its paper text (a section may judge
one quantity against two criteria; the k-th such claim when it has several alike): a claim whose
quantity or criterion was reworded is listed as one gone and one new. An experiment run in one
report only (absent, "not run" or "failed" in the other) gives its verdict row alone: its claims
are not compared one by one, since all of them would be listed as appeared or disappeared. The
"holds" row is given before a "number" or "text" row of the same claim: both are listed when
both changed.
"""

from __future__ import annotations

import math
import re

REL_TOL = 1e-6  # a number of `ours` counts as changed above this relative change
FORMAT = 1  # of the claims record; a record of another format is not compared

# verdicts of a section that has no claims to compare (make_report: c.NOT_RUN, c.FAILED)
NO_CLAIMS = ("not run", "failed")

# numbers as they appear in the text of `ours` ("1.25 (1.22 to 1.28), n = 5", "3.1e+04")
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def relative_change(a: float, b: float) -> float:
    """|a - b| over the larger magnitude: 0 when equal (both 0 included), inf when one is not
    finite and the other differs."""
    if a == b:
        return 0.0
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.inf
    return abs(a - b) / max(abs(a), abs(b))


def numbers_of(claim: dict) -> tuple[list[float], str]:
    """The numbers of a claim's `ours` and the text around them (numbers replaced by '#').
    `value` (the unrounded number), when given, stands for the one number of the text."""
    text = str(claim.get("ours", ""))
    found = [float(m) for m in _NUMBER.findall(text)]
    value = claim.get("value")
    if isinstance(value, (int, float)) and not isinstance(value, bool) and len(found) <= 1:
        found = [float(value)]
    return found, _NUMBER.sub("#", text)


def keyed(claims: list) -> dict:
    """(quantity, paper, k) -> claim, k counting the claims of the same texts, in order."""
    out, seen = {}, {}
    for cl in claims:
        q = (str(cl.get("quantity")), str(cl.get("paper")))
        k = seen.get(q, 0)
        seen[q] = k + 1
        out[q + (k,)] = cl
    return out


def _ours_rows(row: dict, a: dict, b: dict, tol: float) -> list:
    (na, ta), (nb, tb) = numbers_of(a), numbers_of(b)
    row = dict(row, before=a.get("ours"), after=b.get("ours"))
    if ta != tb or len(na) != len(nb):
        return [dict(row, kind="text")] if a.get("ours") != b.get("ours") else []
    worst = max((relative_change(x, y) for x, y in zip(na, nb)), default=0.0)
    if worst <= tol:
        return []
    row = dict(row, kind="number", change=worst)
    if len(na) == 1 and a.get("value") is not None and b.get("value") is not None:
        row["values"] = [na[0], nb[0]]  # the unrounded numbers compared (the shown ones may be equal)
    return [row]


def diff(old: dict, new: dict, tol: float = REL_TOL) -> list:
    """The rows of what changed from the claims record `old` to `new` (module docstring)."""
    old_exps, new_exps = old.get("experiments", {}), new.get("experiments", {})
    names = list(new_exps) + [n for n in old_exps if n not in new_exps]
    rows = []
    for name in names:
        a, b = old_exps.get(name), new_exps.get(name)
        va = a["verdict"] if a else "not run"
        vb = b["verdict"] if b else "not run"
        if va != vb:
            rows.append({"kind": "verdict", "experiment": name, "quantity": None, "paper": None,
                         "before": va, "after": vb})
        if va in NO_CLAIMS or vb in NO_CLAIMS:
            continue
        ka, kb = keyed(a.get("claims", [])), keyed(b.get("claims", []))
        for key in list(kb) + [k for k in ka if k not in kb]:
            ca, cb = ka.get(key), kb.get(key)
            row = {"experiment": name, "quantity": key[0], "paper": key[1]}
            if ca is None:
                rows.append(dict(row, kind="appeared", before=None, after=cb.get("ours")))
            elif cb is None:
                rows.append(dict(row, kind="disappeared", before=ca.get("ours"), after=None))
            else:
                if ca.get("holds") != cb.get("holds"):
                    rows.append(dict(row, kind="holds", before=ca.get("holds"), after=cb.get("holds")))
                rows += _ours_rows(row, ca, cb, tol)
    return rows
