#!/usr/bin/env python3
"""The house's floors: every #include "folder/..." in src/ must point at the same floor or one
below it, so that nothing at the bottom (lanes, the thread pool, the laws) depends on the engine
or the run layer above it. The public headers (include/dembond/) are the model's and run's API
and may be included from any floor; they themselves include only each other.

A new folder must be given a floor here, so that the check cannot silently pass it by."""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]

# lowest first; folders on one floor may include each other
FLOORS = [
    {"core"},                       # lanes, AVX-512 helpers, the thread pool, the stop flag
    {"world", "contact", "bond"},   # the model's state and its laws
    {"neighbors"},                  # contact detection
    {"engine"},                     # the step: reference and fast paths, servo, environment
    {"measure", "scenario"},        # what is measured; what a scenario file says
    {"generate", "output"},         # samples; writers
    {"run"},                        # stages, checkpoint, batch, farm, sweep, calibration, lab
    {"bench"},                      # benchmarks (use the whole library)
]
FLOOR = {folder: i for i, floors in enumerate(FLOORS) for folder in floors}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def main() -> int:
    problems = []
    for folder in sorted(p for p in (ROOT / "src").iterdir() if p.is_dir()):
        if folder.name not in FLOOR:
            problems.append(f"src/{folder.name}/: not given a floor in {pathlib.Path(__file__).name}")
            continue
        for source in sorted(folder.rglob("*.[ch]pp")):
            for target in INCLUDE.findall(source.read_text()):
                top = target.split("/")[0] if "/" in target else folder.name
                if top == "dembond" or top not in FLOOR:
                    continue  # public API, or a generated header
                if FLOOR[top] > FLOOR[folder.name]:
                    problems.append(f"{source.relative_to(ROOT)}: includes {target} "
                                    f"(floor {FLOOR[top]} '{top}' above floor {FLOOR[folder.name]} '{folder.name}')")
    for header in sorted((ROOT / "include" / "dembond").glob("*.hpp")):
        for target in INCLUDE.findall(header.read_text()):
            if not target.startswith("dembond/"):
                problems.append(f"{header.relative_to(ROOT)}: the public API includes a private header {target}")
    for p in problems:
        print(p)
    print(f"{len(problems)} include(s) against the floors" if problems else "every include points at its floor or below")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
