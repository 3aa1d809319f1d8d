"""The check-and-count helper of the report's test scripts: each check prints one line, ok or
FAIL with its detail, and the script's exit status is non-zero if any failed."""

from __future__ import annotations

_failures = 0


def check(what: str, ok: bool, detail="") -> None:
    global _failures
    print(f"{'ok  ' if ok else 'FAIL'} {what}{'' if ok else f': {detail}'}")
    _failures += not ok


def failures() -> int:
    return _failures


def finish() -> int:
    """Prints the count and returns the exit status."""
    print(f"{'FAILED' if _failures else 'passed'}: {_failures} failure(s)")
    return 1 if _failures else 0
