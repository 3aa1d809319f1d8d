"""Figures, deciding numbers and verdicts for the experiments of `dembond paper`.

One module per family of experiments (bond, compaction, shear, wave), each with a list
EXPERIMENTS of `common.Experiment` and the functions figures(run_dir), claims(run_dir) and
verdict(run_dir); `other` draws any other run folder. PAPER_ORDER is the order of the report.
"""

from . import bond, common, compaction, other, shear, wave

FAMILIES = (bond, compaction, shear, wave)
PAPER_ORDER = [exp for module in FAMILIES for exp in module.EXPERIMENTS]
_MODULE_OF = {exp.name: module for module in FAMILIES for exp in module.EXPERIMENTS}


def lookup(name: str):
    """(module, Experiment) that draws the run folder called `name`: an experiment of the
    paper by name (or by name prefix, e.g. `shear-oc-2000`), else the `other` module."""
    exp = common.find_experiment(PAPER_ORDER, name)
    if exp is None:
        return other, other.EXPERIMENTS[0]
    return _MODULE_OF[exp.name], exp


__all__ = ["bond", "common", "compaction", "other", "shear", "wave", "PAPER_ORDER", "lookup"]
