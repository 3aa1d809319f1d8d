#!/usr/bin/python3
"""Build the report of `dembond calibrate`: the convergence of the search (objective and the
largest relative error per evaluation) and the table of achieved against target properties at
the best point, with the fitted parameters and how sure the result is, in DIR/index.html.

    /usr/bin/python3 report/make_calibration_report.py DIR

DIR holds calibration.json, as `dembond calibrate` writes it. Exit status 0 when the page was
written, 1 when calibration.json could not be read, 2 on bad arguments.
"""

from __future__ import annotations

import argparse
import html
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

plt.rcParams.update({"figure.dpi": 100, "savefig.dpi": 110, "font.size": 9, "axes.grid": True, "grid.alpha": 0.3})


def completed(h: dict) -> bool:
    """An evaluation whose runs all ended ok and gave every target's property: its objective is
    a measured one."""
    return h.get("status", "ok") == "ok" and all(v is not None for v in h.get("achieved", {}).values())


def convergence_plot(cal: dict):
    """The figure: objective and largest relative error of each completed evaluation (log
    scale), the tolerance dashed, the best evaluation marked. An evaluation that failed or was
    interrupted (or lacks a property) has no objective to plot (src/run/study/calibrate.cpp gives it
    a finite stand-in, as if 10 times off, so that the search moves away): it is marked by a
    red cross on the axis at its number."""
    history = cal.get("history", [])
    done = [h for h in history if completed(h)]
    lost = [h for h in history if not completed(h)]
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    k = [h["evaluation"] for h in done]
    ax.semilogy(k, [max(h["objective"], 1e-16) for h in done], "o-", ms=3, label="objective (mean squared relative error)")
    ax.semilogy(k, [max(h["max_relative_error"], 1e-16) for h in done], "s-", ms=3, label="largest relative error")
    ax.axhline(cal["tolerance"], color="k", ls="--", lw=1, label=f"tolerance {cal['tolerance']:g}")
    if lost:
        statuses = sorted({h["status"] if h["status"] != "ok" else "a property missing" for h in lost})
        # on the bottom axis (x in data, y in axes fraction): no value on the objective's scale
        ax.plot([h["evaluation"] for h in lost], [0.0] * len(lost), "x", color="tab:red", ms=9, mew=2, clip_on=False,
                transform=ax.get_xaxis_transform(), label=f"{' or '.join(statuses)} (no objective)")
    if "best_evaluation" in cal:
        b = history[cal["best_evaluation"] - 1]
        if completed(b):
            ax.semilogy([b["evaluation"]], [max(b["max_relative_error"], 1e-16)], "r*", ms=12, label="best")
    ax.set_xlabel("evaluation")
    if history:
        ax.set_xlim(0.5, max(h["evaluation"] for h in history) + 0.5)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def convergence_figure(cal: dict, out: Path) -> None:
    fig = convergence_plot(cal)
    fig.savefig(out)
    plt.close(fig)


def tradeoff_plot(cal: dict):
    """The worst pair of targets that were not met together (calibration.json -> conflicts ->
    pairs[0]): every completed evaluation's |relative error| of the one against the other, the
    Pareto front joined, the tolerance as a box (both inside it: both met). None without such a
    pair."""
    pairs = cal.get("conflicts", {}).get("pairs", [])
    if not pairs:
        return None
    a, b = pairs[0]["targets"]
    done = [h for h in cal.get("history", []) if completed(h)]

    def err(h, name):
        return abs(h["achieved"][name] - cal["targets"][name]) / abs(cal["targets"][name])

    fig, ax = plt.subplots(figsize=(4.8, 4.0))
    ax.loglog([err(h, a) for h in done], [err(h, b) for h in done], "o", ms=3, color="0.6", label="evaluations")
    front = pairs[0]["pareto_front"]
    ax.loglog([abs(p[a]) for p in front], [abs(p[b]) for p in front], "o-", ms=4, color="tab:red", label="Pareto front")
    tol = cal["tolerance"]
    ax.axvline(tol, color="k", ls="--", lw=1)
    ax.axhline(tol, color="k", ls="--", lw=1, label=f"tolerance {tol:g}")
    ax.set_xlabel(f"|relative error| of {a}")
    ax.set_ylabel(f"|relative error| of {b}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def conflicts_section(cal: dict, figure: str | None) -> str:
    """What could not be met together, in words, and the trade-off of the worst pair."""
    e = html.escape
    c = cal.get("conflicts")
    if not c or cal.get("converged"):
        return ""
    rows = "".join(
        f"<tr><td>{e(p['targets'][0])} and {e(p['targets'][1])}</td><td>{100 * p['best_alone'][0]:.3g} %</td>"
        f"<td>{100 * p['best_alone'][1]:.3g} %</td><td>{100 * p['best_together']:.3g} % (evaluation {p['at_evaluation']})</td>"
        f"<td>{len(p['pareto_front'])}</td></tr>"
        for p in c.get("pairs", [])
    )
    table = (
        "<table><tr><th>targets</th><th>first alone</th><th>second alone</th><th>both at once</th>"
        f"<th>points on the Pareto front</th></tr>{rows}</table>"
        if rows
        else ""
    )
    img = f'<img src="{figure}" alt="trade-off of the worst pair">' if figure else ""
    return f"""<h2>Targets not met together</h2>
<p>{e(c.get('summary', ''))}.</p>{table}{img}
<p>Over the evaluations made (a local search: other regions of the parameters are not seen).</p>"""


def number(v) -> str:
    return "—" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.5g}"


def page(cal: dict, figure: str, tradeoff: str | None = None) -> str:
    e = html.escape
    certainty = cal.get("certainty", {})
    per_target = certainty.get("targets", {})
    rows = []
    for name, target in cal["targets"].items():
        achieved = cal.get("achieved", {}).get(name)
        c = per_target.get(name, {})
        rel = c.get("relative_error")
        ok = c.get("within_tolerance")
        noise = c.get("relative_noise")
        rows.append(
            f"<tr><td>{e(name)}</td><td>{number(target)}</td><td>{number(achieved)}</td>"
            f"<td>{'—' if rel is None else f'{100 * rel:+.2f} %'}</td>"
            f"<td>{'—' if noise is None else f'{100 * noise:.2f} %'}</td>"
            f"<td class='{'ok' if ok else 'bad'}'>{'yes' if ok else 'no'}</td></tr>"
        )
    params = "".join(
        f"<tr><td>{e(k)}</td><td>{number(v)}</td><td>{number(cal['bounds'][k]['min'])}</td>"
        f"<td>{number(cal['bounds'][k]['max'])}</td><td>{e(cal['bounds'][k]['scale'])}</td>"
        f"<td>{number(cal['bounds'][k]['start'])}</td></tr>"
        for k, v in cal.get("best", {}).items()
    )
    verdict = "every target reached within the tolerance" if cal.get("converged") else "not converged"
    return f"""<!doctype html>
<html><head><meta charset="utf-8"><title>dembond calibrate</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}}table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:.2em .6em;text-align:right}}td:first-child{{text-align:left}}
.ok{{background:#dfd}}.bad{{background:#fdd}}</style></head><body>
<h1>Calibration: {e(verdict)}</h1>
<p>{e(cal.get('method', ''))}, {cal.get('evaluations', 0)} evaluations, {cal.get('runs', 0)} runs of a budget of
{cal.get('budget', 0)}; seeds {e(', '.join(str(s) for s in cal.get('seeds', [])))}; stopped: {e(cal.get('stop_reason', ''))}.
{('<p class="bad">' + e(cal['error']) + '</p>') if cal.get('error') else ''}</p>
<h2>Achieved against target (best evaluation {cal.get('best_evaluation', '—')})</h2>
<table><tr><th>property</th><th>target</th><th>achieved</th><th>error</th><th>sample noise</th><th>within {100 * cal['tolerance']:g} %</th></tr>
{''.join(rows)}</table>
<p>How sure: {e(certainty.get('summary', ''))}.</p>
{conflicts_section(cal, tradeoff)}
<h2>Parameters</h2>
<table><tr><th>key</th><th>best</th><th>min</th><th>max</th><th>scale</th><th>start</th></tr>{params}</table>
<h2>Convergence</h2>
<img src="{figure}" alt="convergence">
<p>Every evaluation, its parameters and properties: <a href="calibration.json">calibration.json</a>;
its runs: the folders eval-NNN/.</p>
</body></html>
"""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", type=Path)
    args = parser.parse_args()
    try:
        cal = json.loads((args.dir / "calibration.json").read_text())
    except (OSError, ValueError) as err:
        print(f"make_calibration_report: {args.dir / 'calibration.json'}: {err}", file=sys.stderr)
        return 1
    convergence_figure(cal, args.dir / "convergence.png")
    tradeoff = None
    fig = None if cal.get("converged") else tradeoff_plot(cal)
    if fig is not None:
        fig.savefig(args.dir / "tradeoff.png")
        plt.close(fig)
        tradeoff = "tradeoff.png"
    (args.dir / "index.html").write_text(page(cal, "convergence.png", tradeoff))
    return 0


if __name__ == "__main__":
    sys.exit(main())
