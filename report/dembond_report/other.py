"""Run folders that are no experiment of the paper: drawn plainly, no claim decided."""

from __future__ import annotations

from . import common as c


def other_figures(run_dir):
    files = c.snapshot_files(run_dir)
    if not files:
        return []
    snap = c.read_vtp(files[-1])
    fig, axes = c.new_figure(size=(6.4, 6.4))
    c.draw_assembly(axes[0, 0], snap, disk_colors=c.cluster_colors(snap.cluster), bond_width=1.0,
                    title=f"last snapshot, t = {c.fmt(snap.time)} s")
    return [c.save_figure(fig, run_dir, "last_snapshot", svg=False)]


def other_claims(run_dir):
    return []


EXPERIMENTS = [
    c.Experiment("other", "–", "Not an experiment of the paper",
                 "This folder is no experiment of the paper; it is shown for completeness, without a "
                 "verdict.", other_figures, other_claims,
                 {"last_snapshot": "The last snapshot; disks coloured by cluster."}),
]


figures, claims, verdict = c.module_api(EXPERIMENTS, default=EXPERIMENTS[0])
