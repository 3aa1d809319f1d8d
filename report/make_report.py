#!/usr/bin/python3
"""Build the report of `dembond paper`: figures and deciding numbers per experiment, and
DIR/index.html, a self-contained page with one section per experiment.

    /usr/bin/python3 report/make_report.py DIR [--source-dir REPO_ROOT] [--jobs N]
        [--baseline FILE] [--dembond-version TEXT]

DIR holds one folder per experiment (each with summary.json). Besides the page it writes
DIR/claims.json, the verdicts and claims in a form the next report can compare with: the page
says what changed since the stored one (experiments/paper/results/report-claims.json, or
--baseline). Exit status 0 when the page was written and every run folder could be read, 1 when
a run folder could not be drawn (the page is written anyway and shows the error), 2 on bad
arguments.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import csv
import datetime
import html
import json
import math
import multiprocessing
import numbers
import os
import re
import shutil
import subprocess
import sys
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from dembond_report import PAPER_ORDER, lookup  # noqa: E402
from dembond_report import changes  # noqa: E402
from dembond_report import common as c  # noqa: E402
from dembond_report import seed_study, shear  # noqa: E402

MAX_TABLE_ROWS = 200
BASELINE = Path("experiments") / "paper" / "results" / "report-claims.json"  # under --source-dir


# --------------------------------------------------------------------------------------
# One run folder -> plain data for its section (runs in a worker process)
# --------------------------------------------------------------------------------------

def _plain(value):
    """Numbers as Python floats/ints so that the section data pickles and prints cleanly."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    try:
        f = float(value)
    except (TypeError, ValueError):
        return str(value)
    return int(f) if isinstance(value, numbers.Integral) else f


def _scenario_link(run_dir: Path, summary: dict, source_dir: Path) -> dict:
    """Copy the scenario file into the run folder; returns {"text", "href"} (href None if not
    found)."""
    name = run_dir.name
    given = summary.get("scenario") or f"experiments/paper/{name}.toml"
    p = Path(given)
    candidates = [p] if p.is_absolute() else [source_dir / p, run_dir.parent / p, run_dir / p, Path.cwd() / p]
    for cand in candidates:
        if cand.is_file():
            target = run_dir / cand.name
            if cand.resolve() != target.resolve():
                shutil.copyfile(cand, target)
            return {"text": str(given), "href": f"{name}/{target.name}"}
    return {"text": str(given), "href": None}


def _table(path: Path):
    with open(path, newline="") as fh:
        rows = [r for r in csv.reader(fh) if r]
    return {"title": path.name, "header": rows[0] if rows else [], "rows": rows[1:MAX_TABLE_ROWS + 1],
            "more": max(0, len(rows) - 1 - MAX_TABLE_ROWS)}


def _meta(summary: dict) -> dict:
    keys = ("status", "disks", "bonds_initial", "steps", "simulated_time", "wall_seconds")
    meta = {k: _plain(summary.get(k)) for k in keys if summary.get(k) is not None}
    meta["stages"] = [{k: _plain(s.get(k)) for k in ("name", "steps", "time", "end_reason")}
                      for s in summary.get("stages") or [] if isinstance(s, dict)]
    return meta


def build_section(run_dir: str, source_dir: str) -> dict:
    """Everything the page shows for one run folder. Never raises: problems go to `errors`."""
    run_dir, source_dir = Path(run_dir), Path(source_dir)
    module, exp = lookup(run_dir.name)
    sec = {"name": run_dir.name, "exp": exp.name, "figures": [], "claims": [], "tables": [],
           "errors": [], "verdict": c.FAILED, "status": "ok", "run_error": None, "meta": {},
           "scenario": None}
    try:
        summary = c.read_summary(run_dir)
    except Exception as exc:  # unreadable summary.json
        sec["errors"].append(f"summary.json: {exc}")
        return sec
    sec["status"] = summary.get("status", "ok")
    sec["run_error"] = summary.get("error")
    sec["meta"] = _meta(summary)
    try:
        sec["scenario"] = _scenario_link(run_dir, summary, source_dir)
    except OSError as exc:
        sec["errors"].append(f"scenario: {exc}")
    if sec["status"] == "failed":
        return sec
    for name in exp.stored:
        stored = source_dir / "experiments" / "paper" / "results" / name
        if stored.is_file() and not (run_dir / name).exists():
            try:
                shutil.copyfile(stored, run_dir / name)
            except OSError as exc:
                sec["errors"].append(f"{name}: {exc}")

    def attempt(what, fn):
        try:
            return fn(run_dir)
        except c.PartialFigures as exc:
            sec["errors"] += [f"{what}: {err}" for err in exc.errors]
            return exc.paths
        except Exception as exc:
            detail = str(exc) if isinstance(exc, c.ReportError) else \
                f"{type(exc).__name__}: {exc}\n{traceback.format_exc(limit=4)}"
            sec["errors"].append(f"{what}: {detail}")
            return None

    for png in attempt("figures", module.figures) or []:
        png = Path(png)
        svg = png.with_suffix(".svg")
        sec["figures"].append({"png": f"{run_dir.name}/{png.name}",
                               "svg": f"{run_dir.name}/{svg.name}" if svg.is_file() else None,
                               "caption": exp.captions.get(png.stem, png.stem)})
    claims = attempt("claims", module.claims)
    if claims is not None:
        sec["claims"] = [{k: _plain(v) for k, v in cl.items()} for cl in claims]
        sec["verdict"] = c.judge(sec["claims"])
    for name in exp.tables:
        if (run_dir / name).is_file():
            sec["tables"].append(_table(run_dir / name))
    return sec


# the sections whose claims read the seed and size study (shear.STUDY_FILES among their stored files)
STUDY_SECTIONS = tuple(exp.name for exp in PAPER_ORDER if set(shear.STUDY_FILES) <= set(exp.stored))


def study_table(out_dir: Path):
    """`dembond paper --full`: the table of its seed and size study (DIR/study), which the
    sections of STUDY_SECTIONS then show in place of the stored one."""
    manifest = out_dir / "study" / "study.json"
    if not manifest.is_file():
        # no study in this batch: a table an earlier --full left in a section gives way to the stored one
        for section in STUDY_SECTIONS:
            shown = out_dir / section / "seeds.json"
            try:
                stale = shown.is_file() and not json.loads(shown.read_text()).get("stored")
            except ValueError:
                stale = True
            if stale:
                for name in shear.STUDY_FILES:
                    (out_dir / section / name).unlink(missing_ok=True)
        return
    provenance = json.loads(manifest.read_text())
    # only the samples this --full run made (an earlier one into the same folder may have left others)
    only = [(int(s), int(provenance["disks"])) for s in provenance.get("seeds", [])] if "disks" in provenance else None
    if seed_study.write(out_dir / "study", out_dir / "study", provenance, only):
        for section in STUDY_SECTIONS:
            if (out_dir / section).is_dir():
                for name in shear.STUDY_FILES:
                    shutil.copyfile(out_dir / "study" / name, out_dir / section / name)


def build_sections(out_dir: Path, source_dir: Path, jobs: int) -> dict:
    runs = sorted(d for d in out_dir.iterdir() if (d / "summary.json").is_file())
    if jobs <= 1 or len(runs) <= 1:
        return {d.name: build_section(str(d), str(source_dir)) for d in runs}
    ctx = multiprocessing.get_context("fork")
    with cf.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
        futures = {d.name: pool.submit(build_section, str(d), str(source_dir)) for d in runs}
        return {name: f.result() for name, f in futures.items()}


# --------------------------------------------------------------------------------------
# The claims record (DIR/claims.json) and the stored one it is compared with
# --------------------------------------------------------------------------------------

def dembond_version(source_dir: Path, given: str | None = None) -> str:
    """What made the runs, for the claims record: `given` (`dembond paper` passes its own
    --version as --dembond-version), else the checkout's version and commit (a report redrawn
    by hand)."""
    if given:
        return given
    version = "unknown"
    try:
        m = re.search(r"project\(dembond\s+VERSION\s+([^\s)]+)", (source_dir / "CMakeLists.txt").read_text())
        version = m.group(1) if m else version
    except OSError:
        pass
    try:
        git = ["git", "-C", str(source_dir)]
        commit = subprocess.run(git + ["rev-parse", "--short=12", "HEAD"], capture_output=True, text=True,
                                timeout=30, check=True).stdout.strip()
        # "+dirty" as the binary's commit says it (cmake/write_commit.cmake): tracked files differ
        dirty = subprocess.run(git + ["status", "--porcelain", "--untracked-files=no"], capture_output=True,
                               text=True, timeout=30, check=True).stdout.strip()
        commit += "+dirty" if dirty else ""
    except (OSError, subprocess.SubprocessError):
        commit = "unknown"
    return f"dembond {version} (checkout at commit {commit}; the report was not started by dembond)"


def verdict_reason(sec) -> str:
    """The one-line reason of a section's verdict (common.reason), or why it has none."""
    if sec is None:
        return "not run: the output folder has no run of it"
    if sec["verdict"] == c.FAILED:
        why = sec["run_error"] if sec["status"] == "failed" else (sec["errors"] or ["no claims"])[0]
        what = "the run failed" if sec["status"] == "failed" else "the report could not read the run"
        return f"{what}: {str(why or 'no error given').splitlines()[0]}"
    return c.reason(sec["claims"])


def claims_record(sections: dict, version: str, date: str) -> dict:
    """DIR/claims.json (report/README.md): per experiment of the page, its verdict, the verdict's
    reason in one line and its claims, `ours` as the page shows it and `value` the number behind
    it (null when it is none)."""
    experiments = {}
    for name, _, sec in ordered(sections):
        claims = []
        for cl in sec["claims"] if sec else []:
            raw = cl["ours"]
            number = isinstance(raw, numbers.Real) and not isinstance(raw, bool) and math.isfinite(raw)
            claims.append({"quantity": str(cl["quantity"]), "ours": c.fmt(raw), "value": raw if number else None,
                           "paper": c.fmt(cl["paper"]), "holds": cl["holds"]})
        experiments[name] = {"verdict": sec["verdict"] if sec else c.NOT_RUN, "reason": verdict_reason(sec),
                             "claims": claims}
    return {"format": changes.FORMAT, "version": version, "date": date, "experiments": experiments}


def read_baseline(path: Path, shown: str):
    """(record, None) from a stored claims record, or (None, why not); `shown` names the file
    on the page (no absolute path)."""
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None, f"No stored report was found ({shown}): there is nothing to compare with."
    except (OSError, ValueError) as exc:
        return None, f"The stored report {shown} could not be read ({exc}): there is nothing to compare with."
    if not isinstance(record, dict) or record.get("format") != changes.FORMAT \
            or not isinstance(record.get("experiments"), dict):
        return None, f"{shown} is no claims record of format {changes.FORMAT}: there is nothing to compare with."
    return record, None


# --------------------------------------------------------------------------------------
# HTML
# --------------------------------------------------------------------------------------

CSS = """
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; margin: 0 auto; max-width: 1180px;
       padding: 1.2em 2em 4em; color: #222; line-height: 1.45; background: #fff; }
h1 { margin-bottom: 0.1em; }
h2 { margin: 0 0 0.4em; border-bottom: 2px solid #ddd; padding-bottom: 0.2em; }
h3 { margin: 1em 0 0.3em; font-size: 1.02em; color: #444; }
.sub { color: #666; margin-top: 0; }
section { margin: 2.2em 0; padding: 1em 1.2em; border: 1px solid #e3e3e3; border-radius: 6px; }
table { border-collapse: collapse; margin: 0.4em 0 0.8em; font-size: 0.92em; }
th, td { border: 1px solid #ddd; padding: 0.3em 0.6em; text-align: left; vertical-align: top; }
th { background: #f4f4f4; }
td.num { font-variant-numeric: tabular-nums; }
td.reason { font-size: 0.9em; max-width: 42em; }
.badge { display: inline-block; padding: 0.08em 0.6em; border-radius: 1em; font-size: 0.85em;
         font-weight: bold; color: #fff; white-space: nowrap; }
.v-reproduced { background: #2e7d32; } .v-partly { background: #e09100; } .v-not { background: #c62828; }
.v-undecided { background: #78909c; } .v-failed { background: #6a1b1a; }
.v-not-run { background: #fff; color: #777; border: 1px solid #aaa; }
.holds-yes { color: #2e7d32; font-weight: bold; } .holds-no { color: #c62828; font-weight: bold; }
.holds-none { color: #888; }
td.holds-yes, td.holds-no, td.holds-none { white-space: nowrap; }
.paper { background: #f7f9fc; border-left: 4px solid #90a4c8; padding: 0.4em 0.9em; }
.figs { display: flex; flex-wrap: wrap; gap: 1em; }
figure { margin: 0; max-width: 100%; }
figure img { max-width: 100%; max-height: 620px; width: auto; height: auto; border: 1px solid #eee; }
figcaption { font-size: 0.86em; color: #555; max-width: 560px; }
.error { background: #fdecea; border-left: 4px solid #c62828; padding: 0.4em 0.9em; white-space: pre-wrap;
         font-family: "DejaVu Sans Mono", monospace; font-size: 0.85em; }
.note { background: #fff8e1; border-left: 4px solid #e09100; padding: 0.4em 0.9em; }
.meta { color: #555; font-size: 0.88em; }
a { color: #1f5fa8; }
"""

SCRIPT = """
window.addEventListener('load', function () {
  var imgs = document.images, ok = 0;
  for (var i = 0; i < imgs.length; i++) {
    if (imgs[i].complete && imgs[i].naturalWidth > 0) ok++;
  }
  document.body.dataset.imagesLoaded = ok + ' of ' + imgs.length;
});
"""

VERDICT_TEXT = {c.REPRODUCED: "reproduced", c.PARTLY: "partly", c.NOT: "not reproduced",
                c.UNDECIDED: "undecided", c.FAILED: "failed", c.NOT_RUN: "not run"}

e = html.escape


def badge(verdict: str) -> str:
    return f'<span class="badge v-{verdict.replace(" ", "-")}">{e(VERDICT_TEXT.get(verdict, verdict))}</span>'


def holds_cell(h) -> str:
    if h is True:
        return '<td class="holds-yes">✓ holds</td>'
    if h is False:
        return '<td class="holds-no">✗ does not hold</td>'
    return '<td class="holds-none">– not decided</td>'


def claims_html(claims) -> str:
    if not claims:
        return "<p>No number decides a claim here.</p>"
    rows = "".join(
        f"<tr><td>{e(cl['quantity'])}</td><td class=\"num\">{e(c.fmt(cl['ours']))}</td>"
        f"<td>{e(c.fmt(cl['paper']))}</td>{holds_cell(cl['holds'])}</tr>"
        for cl in claims)
    return ("<table class=\"claims\"><tr><th>quantity</th><th>ours</th><th>the paper (and our criterion)"
            f"</th><th>holds?</th></tr>{rows}</table>")


def figures_html(figs) -> str:
    items = []
    for f in figs:
        svg = f' · <a href="{e(f["svg"])}">SVG</a>' if f["svg"] else ""
        items.append(f'<figure><a href="{e(f["png"])}"><img src="{e(f["png"])}" alt="{e(f["caption"])}"></a>'
                     f'<figcaption>{e(f["caption"])}{svg}</figcaption></figure>')
    return f'<div class="figs">{"".join(items)}</div>' if items else "<p>No figures.</p>"


def table_html(t) -> str:
    head = "".join(f"<th>{e(h)}</th>" for h in t["header"])
    body = "".join("<tr>" + "".join(f"<td class=\"num\">{e(v)}</td>" for v in r) + "</tr>" for r in t["rows"])
    more = f"<p class=\"meta\">… {t['more']} more rows in {e(t['title'])}</p>" if t["more"] else ""
    return f"<h3>{e(t['title'])}</h3><table><tr>{head}</tr>{body}</table>{more}"


def meta_html(sec) -> str:
    m = sec["meta"]
    parts = []
    if sec["scenario"]:
        s = sec["scenario"]
        parts.append(f'scenario: <a href="{e(s["href"])}">{e(s["text"])}</a>' if s["href"]
                     else f"scenario: {e(s['text'])} (file not found)")
    labels = (("disks", "disks"), ("bonds_initial", "bonds"), ("steps", "steps"),
              ("simulated_time", "simulated s"), ("wall_seconds", "wall s"))
    parts += [f"{c.fmt(m[k])} {label}" for k, label in labels if k in m]
    stages = ", ".join(f"{e(str(s.get('name')))} ({c.fmt(s.get('steps'))} steps"
                       + (f", ended: {e(str(s['end_reason']))}" if s.get("end_reason") else "") + ")"
                       for s in m.get("stages", []))
    text = " · ".join(parts)
    if stages:
        text += f"<br>stages: {stages}"
    return f'<p class="meta">{text}</p>'


def section_html(name: str, exp, sec) -> str:
    verdict = sec["verdict"] if sec else c.NOT_RUN
    paper_heading = f"What the paper reports ({exp.figure})" if exp.figure != "–" else "About this run"
    head = (f'<section id="{e(name)}" data-verdict="{e(verdict)}"><h2>{e(name)} · {e(exp.figure)} '
            f'{badge(verdict)}</h2><p class="sub">{e(exp.title)}</p>'
            f'<div class="paper"><h3>{e(paper_heading)}</h3><p>{e(exp.paper)}</p></div>')
    if sec is None:
        return head + "<p><b>Not run:</b> the output folder has no run of this experiment.</p></section>"
    body = []
    if sec["status"] == "failed":
        body.append(f'<p><b>The run failed.</b></p><div class="error">{e(str(sec["run_error"] or "no error given"))}</div>')
    elif sec["status"] != "ok":
        body.append(f'<p class="note">Run status “{e(str(sec["status"]))}”: the numbers below come from an '
                    f'incomplete run.{(" " + e(str(sec["run_error"]))) if sec["run_error"] else ""}</p>')
    for err in sec["errors"]:
        body.append(f'<p><b>The report could not read this run:</b></p><div class="error">{e(err)}</div>')
    if sec["status"] != "failed":
        body.append("<h3>Our figures</h3>" + figures_html(sec["figures"]))
        body.append("<h3>The deciding numbers</h3>" + claims_html(sec["claims"]))
        held = sum(1 for cl in sec["claims"] if cl["holds"] is True)
        decided = sum(1 for cl in sec["claims"] if cl["holds"] is not None)
        body.append(f"<p><b>Verdict:</b> {badge(verdict)} ({held} of {decided} decided claims hold)</p>")
        body += [table_html(t) for t in sec["tables"]]
    body.append(meta_html(sec))
    return head + "".join(body) + "</section>"


# a row of the table, and how many of the kind (the line above the table)
CHANGE_TEXT = {"verdict": ("verdict", "verdicts changed"), "appeared": ("new claim", "new claims"),
               "disappeared": ("claim gone", "claims gone"), "holds": ("holds?", "holds changed"),
               "number": ("number", "numbers changed"), "text": ("shown value", "shown values changed")}


def _change_cell(row, k: int) -> str:
    value = row["before" if k == 0 else "after"]
    if row["kind"] == "verdict":
        return f"<td>{badge(value)}</td>"
    if row["kind"] == "holds":
        return holds_cell(value)
    shown = e(c.fmt(value))
    if "values" in row:  # the unrounded number, which the shown one may round away
        shown += f'<br><span class="meta">{row["values"][k]:.10g}</span>'
    return f'<td class="num">{shown}</td>'


def claim_text(row) -> str:
    if row["quantity"] is None:
        return ""
    return f'{e(row["quantity"])}<br><span class="meta">paper: {e(row["paper"])}</span>'


def changes_html(baseline, why_not, rows, shown: str) -> str:
    """The section "What changed since the stored report": changes.diff's rows as a table;
    experiments this report did not run, in one line."""
    title = "What changed since the stored report"
    if baseline is None:
        return f'<div id="changes" data-changes="none"><h2>{e(title)}</h2><p>{e(why_not)}</p></div>'
    when = f"{baseline.get('date', 'no date')}, {baseline.get('version', 'no version')}"
    not_run = [r["experiment"] for r in rows if r["kind"] == "verdict" and r["after"] == c.NOT_RUN]
    listed = [r for r in rows if not (r["kind"] == "verdict" and r["after"] == c.NOT_RUN)]
    tol = (f"A number counts as changed when it moved by more than a relative {changes.REL_TOL:g} "
           f"(the unrounded value where the claim has one, else the numbers of the shown text).")
    body = [f"<p>Compared with {e(shown)}. {e(tol)}</p>"]
    if not rows:
        body.append("<p><b>Nothing changed:</b> the same verdicts and the same claims, and no number moved.</p>")
    if not_run:
        body.append(f"<p class=\"meta\">Not run in this report, so not compared: {e(', '.join(not_run))}.</p>")
    if listed:
        counts = {}
        for r in listed:
            counts[r["kind"]] = counts.get(r["kind"], 0) + 1
        body.append("<p>" + e(", ".join(f"{n} {CHANGE_TEXT[k][1]}" for k, n in counts.items())) + ".</p>")
        trs = []
        for r in listed:
            what = CHANGE_TEXT[r["kind"]][0]
            if r["kind"] == "number":
                what += f" (by {r['change']:.2g} relative)" if math.isfinite(r["change"]) else " (to or from no number)"
            name = e(r["experiment"])
            trs.append(f'<tr data-kind="{e(r["kind"])}" data-experiment="{name}"><td><a href="#{name}">{name}</a></td>'
                       f'<td>{claim_text(r)}</td><td>{e(what)}</td>'
                       f'{_change_cell(r, 0)}{_change_cell(r, 1)}</tr>')
        body.append("<table class=\"changes\"><tr><th>experiment</th><th>claim</th><th>what changed</th>"
                    f"<th>stored</th><th>now</th></tr>{''.join(trs)}</table>")
    return (f'<div id="changes" data-changes="{len(rows)}"><h2>{e(title)} ({e(when)})</h2>'
            + "".join(body) + "</div>")


def ordered(sections: dict):
    """(name, Experiment, section or None) in the paper's order, then any other folder."""
    out = [(exp.name, exp, sections.get(exp.name)) for exp in PAPER_ORDER]
    known = {exp.name for exp in PAPER_ORDER}
    out += [(name, lookup(name)[1], sections[name]) for name in sorted(sections) if name not in known]
    return out


def page(sections: dict, out_dir: Path, now: str, changes_part: str) -> str:
    rows, parts = [], []
    counts = {}
    for name, exp, sec in ordered(sections):
        verdict = sec["verdict"] if sec else c.NOT_RUN
        counts[verdict] = counts.get(verdict, 0) + 1
        held = "–"
        if sec and sec["claims"]:
            held = f"{sum(cl['holds'] is True for cl in sec['claims'])} / " \
                   f"{sum(cl['holds'] is not None for cl in sec['claims'])}"
        wall = c.fmt(sec["meta"].get("wall_seconds")) if sec else "–"
        rows.append(f'<tr><td><a href="#{e(name)}">{e(name)}</a></td><td>{e(exp.figure)}</td>'
                    f"<td>{e(exp.title)}</td><td>{badge(verdict)}</td><td class=\"reason\">{e(verdict_reason(sec))}</td>"
                    f"<td class=\"num\">{held}</td><td class=\"num\">{wall}</td></tr>")
        parts.append(section_html(name, exp, sec))
    tally = ", ".join(f"{n} {VERDICT_TEXT.get(v, v)}" for v, n in counts.items())
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>dembond: Trent &amp; Margolin, reproduced</title>
<style>{CSS}</style>
<script>{SCRIPT}</script>
</head><body>
<h1>dembond: the paper, experiment by experiment</h1>
<p class="sub">Trent &amp; Margolin, “Microstructural effects in static and dynamic numerical experiments”
— the model's runs set against what the paper reports. Generated {e(now)} from {e(str(out_dir))}.</p>
<h2 id="overview">Overview</h2>
<p>{e(tally)}. A verdict is computed from the deciding numbers of each section: <i>reproduced</i> when
every claim that a number could decide holds, <i>partly</i> when some do, <i>not reproduced</i> when none
does, <i>undecided</i> when no number could decide; <i>why</i> names the claims that fail, with our number
against the paper's, and those a study leaves undecided at its number of seeds.</p>
<table><tr><th>experiment</th><th>paper</th><th>what</th><th>verdict</th><th>why</th><th>claims holding</th><th>wall s</th></tr>
{"".join(rows)}</table>
{changes_part}
{"".join(parts)}
</body></html>
"""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("out_dir", type=Path, help="the folder `dembond paper --out` wrote")
    ap.add_argument("--source-dir", type=Path, default=Path(__file__).resolve().parent.parent,
                    help="the repository root, to find the scenario files (default: this checkout)")
    ap.add_argument("--jobs", type=int, default=min(4, os.cpu_count() or 1),
                    help="run folders drawn at once (default: up to 4)")
    ap.add_argument("--baseline", type=Path,
                    help=f"the claims record to compare with (default: SOURCE_DIR/{BASELINE.as_posix()})")
    ap.add_argument("--dembond-version", help="the version written to claims.json (default: the --version of "
                    "the dembond that started this script, else the checkout's)")
    args = ap.parse_args(argv)
    if not args.out_dir.is_dir():
        print(f"make_report: no such folder {args.out_dir}", file=sys.stderr)
        return 2
    out_dir = args.out_dir.resolve()
    source_dir = args.source_dir.resolve()
    study_table(out_dir)
    sections = build_sections(out_dir, source_dir, args.jobs)
    # one moment for the page and the record (UTC, as the study manifests write it)
    now = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0)
    record = claims_record(sections, dembond_version(source_dir, args.dembond_version),
                           now.strftime("%Y-%m-%dT%H:%M:%SZ"))
    (out_dir / "claims.json").write_text(json.dumps(record, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    baseline_path = args.baseline if args.baseline else source_dir / BASELINE
    shown = args.baseline.name if args.baseline else BASELINE.as_posix()
    baseline, why_not = read_baseline(baseline_path, shown)
    rows = changes.diff(baseline, record) if baseline else []
    index = out_dir / "index.html"
    index.write_text(page(sections, out_dir, now.strftime("%Y-%m-%d %H:%M UTC"),
                          changes_html(baseline, why_not, rows, shown)), encoding="utf-8")
    broken = [name for name, sec in sections.items() if sec["errors"]]
    for name in broken:
        for err in sections[name]["errors"]:
            print(f"make_report: {name}: {err.splitlines()[0]}", file=sys.stderr)
    print(f"make_report: wrote {index} ({len(sections)} run folders)")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
