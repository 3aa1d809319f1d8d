#!/usr/bin/python3
"""Test of the report generator: fixtures -> make_report.py -> index.html, checked as text
and, if /usr/bin/chromium is installed, rendered in headless Chromium.

    /usr/bin/python3 tests/report/test_report.py [--keep DIR]

Prints one line per check and a final `N passed, M failed` (plus skipped checks); exits
non-zero if any check failed. --keep writes the fixtures and the report into DIR and leaves
them there: DIR/out (the run folders, index.html and the browser's screenshot.png) and
DIR/source (stand-in scenario files).
"""

from __future__ import annotations

import argparse
import html
import html.parser
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT / "report"))

import make_fixtures  # noqa: E402
import numpy as np  # noqa: E402
from dembond_report import PAPER_ORDER, bond, common, shear, stats, wave  # noqa: E402

CHROMIUM = Path("/usr/bin/chromium")
RESULTS = {"passed": 0, "failed": 0, "skipped": 0}


def check(name: str, ok: bool, detail: str = ""):
    RESULTS["passed" if ok else "failed"] += 1
    print(f"{'ok  ' if ok else 'FAIL'} {name}" + ("" if ok or not detail else f": {detail}"))


def skip(name: str, why: str):
    RESULTS["skipped"] += 1
    print(f"skip {name}: {why}")


class Page(html.parser.HTMLParser):
    """Section ids with their verdicts and text, and every <img src>."""

    def __init__(self):
        super().__init__()
        self.sections, self.images, self._current = {}, [], None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "section" and "id" in a:
            self._current = a["id"]
            self.sections[a["id"]] = {"verdict": a.get("data-verdict"), "text": ""}
        elif tag == "img":
            self.images.append(a.get("src", ""))

    def handle_endtag(self, tag):
        if tag == "section":
            self._current = None

    def handle_data(self, data):
        if self._current:
            self.sections[self._current]["text"] += data


# ------------------------------------------------------------------------- unit checks

def unit_checks(fixtures: Path):
    check("is_increasing: monotone peaks", common.is_increasing([1.0, 2.0, 3.5]))
    check("is_increasing: non-monotone peaks", not common.is_increasing([1.0, 3.0, 2.0]))
    check("is_increasing: NaN is not monotone", not common.is_increasing([1.0, float("nan"), 3.0]))
    curves = [(lam, np.array([0.0, 1.0]), np.array([0.0, f])) for lam, f in ((0.1, 1.0), (1, 2.0), (2, 3.0))]
    check("bond-rate peaks", bond.peak_forces(curves) == [1.0, 2.0, 3.0])

    T, F, N = True, False, None
    cl = lambda *h: [common.claim("q", 1.0, "p", x) for x in h]  # noqa: E731
    check("verdict: all hold -> reproduced", common.judge(cl(T, T, N)) == common.REPRODUCED)
    check("verdict: some hold -> partly", common.judge(cl(T, F)) == common.PARTLY)
    check("verdict: none holds -> not", common.judge(cl(F, F, N)) == common.NOT)
    check("verdict: nothing decided -> undecided", common.judge(cl(N)) == common.UNDECIDED)
    check("verdict: no claims -> undecided", common.judge([]) == common.UNDECIDED)
    check("reason: all decided hold, the undecided one (information) not named", common.reason(cl(T, T, N)) ==
          "both decided claims hold")
    mixed = [common.claim("peak / residual", 1.44, "< 1.1", False), common.claim("rise", 2.0, "> 1", True),
             common.claim("peak, 5 seeds at 2000 disks (stored study: seeds.csv)", "mean 1.15", "< 1.1", None,
                          short="peak, 5 seeds at 2000 disks", undecided=True)]
    check("reason: the failing claim with ours and the paper's, the counted undecided one by its short name",
          common.reason(mixed) == "1 of 2 decided claims hold; fails: peak / residual: ours 1.44, paper: < 1.1; "
          "undecided at this n: peak, 5 seeds at 2000 disks", common.reason(mixed))
    check("reason: more than two undecided are counted", common.reason(mixed[1:2] + mixed[2:] * 3).endswith(
          "undecided at this n: 3 claims"), common.reason(mixed[1:2] + mixed[2:] * 3))
    check("reason: nothing decided", common.reason(cl(N)) == "no number decides a claim")
    check("undecided is only a claim without a decision", not common.claim("q", 1, "p", True, undecided=True)["undecided"])

    check("arrival order: bottom to top", wave.in_order({1: 0.0, 2: 1.0, 3: 2.0}))
    check("arrival order: out of order", not wave.in_order({1: 0.0, 2: 2.0, 3: 1.0}))
    check("arrival order: a region reached above an unreached one", not wave.in_order({1: 0.0, 2: None, 3: 1.0}))
    # the fixtures' fronts: 450 and 1750 m/s on the polydisperse deposit, 500 and 1800 on equal disks
    both = wave.claims(fixtures / "wave-stiff-poly")[-1]
    ratios = [float(v) for v in both["ours"].split("; ")]
    check("wave-stiff-poly: stiff / soft speed on both deposits, poly within 10 % of sqrt(15)",
          abs(ratios[0] - 1750 / 450) < 0.1 and abs(ratios[1] - 1800 / 500) < 0.1 and both["holds"] is True, str(both))
    t = np.array([0.0, 1.0, 2.0, 3.0])
    check("first_crossing interpolates", abs(common.first_crossing(t, [0, 0, -1, -1], 0.5) - 1.5) < 1e-12)
    check("first_crossing: never", common.first_crossing(t, [0, 0, 0, 0], 0.5) is None)

    h = np.array([[10.0, 2.0], [0.0, 10.0]])
    d = common.minimum_image(np.array([[9.0, 0.5], [1.0, 9.5]]), h, (True, True))
    check("minimum image in a sheared cell", np.allclose(d, [[-1.0, 0.5], [-1.0, -0.5]]), str(d))
    check("minimum image off when not periodic",
          np.allclose(common.minimum_image(np.array([[9.0, 0.0]]), h, (False, False)), [[9.0, 0.0]]))

    snap = common.read_vtp(common.snapshot_files(fixtures / "compaction")[0])
    check("vtp: disks, radii, bonds read", len(snap.x) == 60 and np.allclose(snap.radius, 0.5)
          and snap.bonds.shape[1] == 2 and len(snap.intact_fraction) == len(snap.bonds))
    check("vtp: cell and periodicity read", snap.periodic == (True, True) and np.allclose(snap.cell_h, 10 * np.eye(2)))
    lengths = np.linalg.norm(snap.bond_vectors(), axis=1)
    check("vtp: bonds across the boundary drawn by minimum image", lengths.max() < 1.5 + 1e-9, str(lengths.max()))

    tab = common.read_csv(fixtures / "bond-cycle" / "series.csv")
    n = bond.cycle_numbers(tab)
    check("bond-cycle: secant unloading ratio 1", abs(n["unload_ratio"] - 1) < 1e-6, str(n))
    check("bond-cycle: intact compression ratio 1", abs(n["compression_ratio"] - 1) < 1e-6, str(n))
    check("bond-cycle: no growth on reload", n["reload_growth"] == 0.0, str(n))

    ramp = {"stage": np.array(["shear"] * 50, dtype=object), "ev": np.linspace(0, 1, 50),
            "p": np.ones(50), "tau": np.minimum(np.linspace(0, 2, 50), 1.0), "gamma": np.linspace(0, 1, 50)}
    s = shear.shear_numbers(ramp)
    check("shear: residual of a rise to 1", abs(s["residual"] - 1) < 1e-12 and s["servo"] == 0, str(s))
    check("shear: too short a shear stage gives None, not NaN",
          shear.shear_numbers({k: v[:2] for k, v in ramp.items()})["residual"] is None)
    check("t quantiles (95 %, two-sided) for 1, 4, 29 degrees of freedom",
          [round(stats.t_quantile(0.975, df), 3) for df in (1, 4, 29)] == [12.706, 2.776, 2.045])
    n, mean, lo, hi = stats.mean_interval([1.0, 2.0, 3.0, float("nan")])
    check("mean interval of 1, 2, 3 (NaN dropped): 2 +- 4.303/sqrt(3)",
          n == 3 and mean == 2.0 and abs(hi - 2.0 - 4.302653 / 3 ** 0.5) < 1e-5 and abs(lo + hi - 4.0) < 1e-12)
    check("one value: no interval, undecided", stats.decide_above(*stats.mean_interval([5.0])[2:], 0.0) is None)
    check("interval above, below, across a limit",
          (stats.decide_above(1.1, 1.3, 1.0), stats.decide_above(0.7, 0.9, 1.0), stats.decide_above(0.9, 1.1, 1.0))
          == (True, False, None))
    check("interval inside, outside, across a band",
          (stats.decide_within(1.2, 1.3, 1.15, 1.35), stats.decide_within(1.4, 1.9, 1.15, 1.35),
           stats.decide_within(1.1, 1.2, 1.15, 1.35)) == (True, False, None))
    check("fmt never prints nan", common.fmt(float("nan")) == "–" and common.fmt(None) == "–")
    check("eq. 1 at beta/alpha = 0.5, delta = 0.01 (docs/bond-model.md: 0.18)",
          abs(float(bond.eq1_relative(0.5, 0.5, 0.01)) - 0.18) < 0.005)
    # docs/bond-model.md's table of the largest gap between eq. 1 and the line 1 - beta/alpha,
    # which decides the width of Fig. 4: every cell as eq. 1 gives it, to the digits shown
    doc = (ROOT / "docs" / "bond-model.md").read_text(encoding="utf-8")
    header = re.search(r"^\| α \| δ = ([^\n]*)\|\n\|[-|]+\|\n((?:\| [0-9.]+ \|[^\n]*\n)+)", doc, re.M)
    check("docs/bond-model.md has the table of eq. 1's gap from the line", header is not None)
    if header:
        deltas = [float(d) for d in header.group(1).replace("δ =", "").split("|") if d.strip()]
        grid = np.linspace(0.0, 1.0, 2001)
        wrong = []
        for line in header.group(2).strip().splitlines():
            cells = [x.strip().strip("*") for x in line.strip("|").split("|")]
            alpha = float(cells[0])
            for delta, shown in zip(deltas, cells[1:]):
                gap = float(np.max(np.abs(bond.eq1_relative(alpha, grid, delta) - (1.0 - grid))))
                digits = len(shown.split(".")[1]) if "." in shown else 0
                if abs(gap - float(shown)) > 0.5 * 10.0 ** -digits + 1e-12:
                    wrong.append(f"α = {alpha:g}, δ = {delta:g}: the doc says {shown}, eq. 1 gives {gap:.4f}")
        check("docs/bond-model.md's gap table is eq. 1's", not wrong, "; ".join(wrong))


# ------------------------------------------------------------------------- the report

# shear-oc: its own run holds, and so do the 5 seeds at 244 disks (1.24, interval 1.18 to
# 1.31), but the 2 seeds at 2000 disks (1.62, interval 1.37 to 1.87) do not; pooled, the sizes
# would have hidden it
EXPECTED = {  # fixture -> verdict
    "bond-stiffness": "partly", "bond-rate": "reproduced", "bond-cycle": "reproduced",
    "compaction": "reproduced", "shear-nc": "reproduced", "shear-oc": "partly",
    "shear-nc-unbonded": "failed", "shear-oc-unbonded": "not run", "wave-soft": "reproduced",
    "wave-stiff": "reproduced", "wave-soft-poly": "reproduced", "wave-stiff-poly": "reproduced",
    "wave-breakable": "reproduced", "wave-soft-short": "partly",
    "custom-run": "undecided",
}


def report_checks(out: Path, source: Path) -> Page | None:
    proc = subprocess.run([sys.executable, str(ROOT / "report" / "make_report.py"), str(out),
                           "--source-dir", str(source)], capture_output=True, text=True, timeout=600)
    check("make_report.py exits 0", proc.returncode == 0, proc.stderr[-2000:])
    index = out / "index.html"
    check("index.html written", index.is_file())
    if not index.is_file():
        return None
    text = index.read_text(encoding="utf-8")
    page = Page()
    page.feed(text)
    for name, verdict in EXPECTED.items():
        sec = page.sections.get(name)
        check(f"section {name} present", sec is not None)
        if sec is not None:
            check(f"section {name}: verdict {verdict}", sec["verdict"] == verdict, f"got {sec['verdict']}")
    order = [n for n in page.sections if n in {e.name for e in PAPER_ORDER}]
    check("sections in the paper's order", order == [e.name for e in PAPER_ORDER], str(order))
    others = list(page.sections)[len(PAPER_ORDER):]
    check("other folders after the paper's", others == ["custom-run", "wave-soft-short"], str(others))
    failed = page.sections.get("shear-nc-unbonded", {"text": ""})["text"]
    check("failed run shows its error", make_fixtures.FAILED_ERROR in failed and "failed" in failed)
    check("missing run listed as not run", "Not run" in page.sections.get("shear-oc-unbonded", {"text": ""})["text"])
    check("overview table links every section",
          all(f'href="#{n}"' in text for n in EXPECTED))
    check("every experiment with figures shows images", len(page.images) >= 20, str(len(page.images)))
    missing = [src for src in page.images if not (out / src).is_file()]
    check("every <img src> is a file", not missing, str(missing))
    not_png = [src for src in page.images if (out / src).is_file() and (out / src).read_bytes()[:8] != b"\x89PNG\r\n\x1a\n"]
    check("every image is a PNG", not not_png, str(not_png))
    external = re.findall(r'(?:src|href)="(?:https?:)?//[^"]*"', text)
    check("no network resources", not external, str(external))
    check("no NaN in the page", not re.search(r"\bnan\b", text, re.IGNORECASE))
    check("scenario link copied into the run folder",
          'href="compaction/compaction.toml"' in text and (out / "compaction" / "compaction.toml").is_file())
    oc = page.sections["shear-oc"]["text"]
    check("stored seed study copied into shear-oc and shown", (out / "shear-oc" / "seeds.csv").is_file()
          and "5 seeds at 244 disks" in oc and "2 seeds at 2000 disks" in oc
          and "undecided at this n" not in oc and "not reproduced" in oc, oc[-600:])
    record = json.loads((out / "claims.json").read_text(encoding="utf-8"))["experiments"]
    check("claims.json: every experiment has its verdict's reason", all(r.get("reason") for r in record.values()),
          [n for n, r in record.items() if not r.get("reason")])
    reason = record["shear-oc"]["reason"]
    check("claims.json: shear-oc's reason names the failing 2000-disk claim with ours and the paper's",
          reason.startswith("6 of 7 decided claims hold; fails: smoothed peak τ / residual of shear-nc, 2 seeds at 2000 "
                            "disks: ours mean 1.62")
          and "paper: 1.25: peak 25 % above (± 0.1)" in reason and "stored study" not in reason
          # the fixture's study measures one of the run's own claims (the peak): the verdict rests on it there
          and reason.endswith("; one of this run's claims rests on the seed and size study at 2000 disks"), reason)
    check("claims.json: a failed run's reason is its error, a missing one's says not run",
          record["shear-nc-unbonded"]["reason"] == f"the run failed: {make_fixtures.FAILED_ERROR.splitlines()[0]}"
          and record["shear-oc-unbonded"]["reason"].startswith("not run"),
          (record["shear-nc-unbonded"]["reason"], record["shear-oc-unbonded"]["reason"]))
    overview = text.split('<h2 id="overview">', 1)[-1].split("</table>", 1)[0]
    check("overview: a why column with each verdict's reason",
          "<th>why</th>" in overview and all(html.escape(r["reason"]) in overview for r in record.values()))
    nc = page.sections["shear-nc"]["text"]
    check("shear-nc: a study without its columns leaves the run to decide, and says so",
          "does not measure it" in nc and "outside the verdict" not in nc, nc[-800:])
    check("interrupted run marked as such", "incomplete run" in page.sections["wave-soft-short"]["text"]
          and make_fixtures.INTERRUPTED_ERROR in page.sections["wave-soft-short"]["text"])
    check("verdict is computed, not copied: stiff deviation shown",
          "0.11" in page.sections["bond-stiffness"]["text"])
    return page


def damaged_run_checks(fixtures: Path, work: Path, source: Path):
    """A compaction run that lost its snapshots: the other figures are still drawn, the page
    says what is missing, and make_report.py exits 1. With the fixtures' source folder, as the
    report checks: the repository's own stored studies (experiments/paper/results/) would be
    copied in otherwise and decide the verdict instead of the fixture."""
    out = work / "damaged"
    shutil.copytree(fixtures / "compaction", out / "compaction")
    shutil.rmtree(out / "compaction" / "snapshots")
    (out / "compaction" / "snapshots.pvd").unlink()
    for f in (out / "compaction").glob("fig*"):
        f.unlink()
    proc = subprocess.run([sys.executable, str(ROOT / "report" / "make_report.py"), str(out), "--jobs", "1",
                           "--source-dir", str(source)],
                          capture_output=True, text=True, timeout=300)
    check("damaged run: make_report.py exits 1", proc.returncode == 1, f"rc {proc.returncode}")
    text = (out / "index.html").read_text(encoding="utf-8") if (out / "index.html").is_file() else ""
    check("damaged run: the page says what is missing", "has no snapshots" in text)
    check("damaged run: Fig. 8 still drawn", (out / "compaction" / "fig08_pressure.png").is_file()
          and 'src="compaction/fig08_pressure.png"' in text)
    check("damaged run: claims still decided", 'data-verdict="reproduced"' in text)
    check("damaged run: other experiments listed as not run", text.count('data-verdict="not run"') == len(PAPER_ORDER) - 1)


def browser_checks(out: Path, page: Page):
    if not CHROMIUM.exists():
        skip("browser", f"{CHROMIUM} is not installed")
        return
    profile = tempfile.mkdtemp(prefix="dembond-chromium-")
    base = [str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-dev-shm-usage",
            f"--user-data-dir={profile}"]
    url = (out / "index.html").as_uri()
    try:
        dom = subprocess.run(base + ["--virtual-time-budget=5000", "--dump-dom", url],
                             capture_output=True, text=True, timeout=180)
        check("chromium --dump-dom runs", dom.returncode == 0 and "<body" in dom.stdout, dom.stderr[-1500:])
        rendered = Page()
        rendered.feed(dom.stdout)
        missing = [n for n in EXPECTED if n not in rendered.sections]
        check("browser shows every section", not missing, str(missing))
        m = re.search(r'data-images-loaded="(\d+) of (\d+)"', dom.stdout)
        check("browser loaded every image", m is not None and m.group(1) == m.group(2)
              and int(m.group(2)) == len(page.images), m.group(0) if m else "no data-images-loaded")
        shot = out / "screenshot.png"
        subprocess.run(base + ["--hide-scrollbars", f"--screenshot={shot}", "--window-size=1200,3000", url],
                       capture_output=True, text=True, timeout=180)
        check("browser screenshot is a PNG", shot.is_file() and shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
              and shot.stat().st_size > 10000)
    except subprocess.TimeoutExpired as exc:
        check("chromium finishes", False, str(exc))
    finally:
        shutil.rmtree(profile, ignore_errors=True)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--keep", type=Path, help="write fixtures and report here and keep them")
    args = ap.parse_args()
    work = args.keep.resolve() if args.keep else Path(tempfile.mkdtemp(prefix="dembond-report-"))
    if args.keep and work.exists():
        shutil.rmtree(work)
    out, source = work / "out", work / "source"
    try:
        make_fixtures.write_fixtures(out, source)
        unit_checks(out)
        page = report_checks(out, source)
        damaged_run_checks(out, work, source)
        if page is not None:
            browser_checks(out, page)
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    tail = f", {RESULTS['skipped']} skipped" if RESULTS["skipped"] else ""
    print(f"{RESULTS['passed']} passed, {RESULTS['failed']} failed{tail}")
    return 1 if RESULTS["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
