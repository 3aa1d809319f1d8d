#!/usr/bin/python3
"""End to end: `dembond paper --only ...` on real runs, then the report in headless Chromium.

    /usr/bin/python3 tests/report/test_paper_e2e.py PATH/TO/dembond [EXPERIMENT,...]

Runs the fast experiments of the paper into a temporary folder, checks that the command
exits 0, that index.html has a section per experiment with a computed verdict (not failed)
and that Chromium shows every section and loads every image. Prints `N passed, M failed`.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from test_report import CHROMIUM, RESULTS, Page, check, skip  # noqa: E402

FAST = "bond-stiffness,bond-rate,bond-rate-ligament,bond-cycle"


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
