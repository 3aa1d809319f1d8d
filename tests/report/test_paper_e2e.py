#!/usr/bin/python3
"""End to end: `dembond paper --only ...` on real runs, then the report in headless Chromium.

    /usr/bin/python3 tests/report/test_paper_e2e.py PATH/TO/dembond [EXPERIMENT,...]

Runs the fast experiments of the paper into a temporary folder, checks that the command
exits 0, that index.html has a section per experiment with a computed verdict (not failed),
that claims.json holds those verdicts and the binary's version, that the page compares them with
the stored report (experiments/paper/results/report-claims.json) and finds no change in the
experiments run, and that Chromium shows every section and loads every image. Prints
`N passed, M failed`.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from test_changes import parse as parse_changes  # noqa: E402
from test_report import CHROMIUM, RESULTS, Page, check, skip  # noqa: E402

STORED = HERE.parent.parent / "experiments" / "paper" / "results" / "report-claims.json"

FAST = "bond-stiffness,bond-rate,bond-rate-ligament,bond-cycle"


def claims_checks(binary: Path, work: Path, names, page: Page):
    """claims.json and the section "What changed since the stored report"."""
    path = work / "claims.json"
    check("claims.json written", path.is_file())
    if not path.is_file():
        return
    record = json.loads(path.read_text(encoding="utf-8"))
    run = {n: x["verdict"] for n, x in record["experiments"].items() if x["verdict"] != "not run"}
    check("claims.json: the verdicts of the page", run == {n: page.sections[n]["verdict"] for n in names
                                                            if n in page.sections}, str(run))
    check("claims.json: every run experiment with its claims", all(record["experiments"][n]["claims"] for n in names))
    version = subprocess.run([str(binary), "--version"], capture_output=True, text=True).stdout.strip()
    check("claims.json: the version of the dembond that ran", record["version"] == version,
          f"{record['version']!r} != {version!r}")
    changes = parse_changes((work / "index.html").read_text(encoding="utf-8"))
    check("section 'What changed since the stored report' present",
          changes.count is not None and "What changed since the stored report" in changes.text, changes.text[:300])
    if not STORED.is_file():
        check("no stored report: the section says so", changes.count == "none", changes.text[:300])
        return
    stored = json.loads(STORED.read_text(encoding="utf-8"))
    check("the section names the stored report's date and version",
          f"({stored['date']}, {stored['version']})" in changes.text, changes.text[:300])
    # the fast experiments are deterministic: a change here is a change of the model, to be
    # stored (experiments/paper/studies/store-report-claims) with the commit that makes it
    moved = [r for r in changes.rows if r[1] in names]
    check("no change of the run experiments since the stored report (else refresh it: "
          "experiments/paper/results/README.md)", not moved, f"{moved}: {changes.text[:1500]}")


def main() -> int:
    binary = Path(sys.argv[1])
    names = (sys.argv[2] if len(sys.argv) > 2 else FAST).split(",")
    work = Path(tempfile.mkdtemp(prefix="dembond-paper-"))
    try:
        run = subprocess.run([str(binary), "paper", "--only", ",".join(names), "--out", str(work)],
                             capture_output=True, text=True, timeout=600)
        check("dembond paper exits 0", run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:])
        index = work / "index.html"
        check("index.html written", index.is_file())
        if not index.is_file():
            return 1
        page = Page()
        page.feed(index.read_text())
        for name in names:
            section = page.sections.get(name)
            check(f"section {name}", section is not None)
            if section:
                check(f"{name} has a computed verdict", section["verdict"] in {"reproduced", "partly", "not reproduced"},
                      str(section["verdict"]))
        claims_checks(binary, work, names, page)
        check("every image file exists", all((work / src).is_file() for src in page.images) and page.images,
              str([s for s in page.images if not (work / s).is_file()]))
        if not CHROMIUM.exists():
            skip("browser", f"{CHROMIUM} is not installed")
        else:
            profile = tempfile.mkdtemp(prefix="dembond-chromium-")
            dom = subprocess.run([str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu",
                                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                                  "--no-first-run", "--disable-dev-shm-usage", f"--user-data-dir={profile}",
                                  "--virtual-time-budget=5000", "--dump-dom", index.as_uri()],
                                 capture_output=True, text=True, timeout=180)
            shutil.rmtree(profile, ignore_errors=True)
            shown = Page()
            shown.feed(dom.stdout)
            check("browser shows every section", all(n in shown.sections for n in names))
            m = re.search(r'data-images-loaded="(\d+) of (\d+)"', dom.stdout)
            check("browser loaded every image", m is not None and m.group(1) == m.group(2) == str(len(page.images)),
                  m.group(0) if m else "no data-images-loaded")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"{RESULTS['passed']} passed, {RESULTS['failed']} failed")
    return 1 if RESULTS["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
