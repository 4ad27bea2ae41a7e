"""Equivalent mutants of the pipeline, report-verdict and flight-software targets of
benchmarks/mutation.py: mutant name → why no test can tell it from the original."""

from __future__ import annotations

EQUIVALENT: dict[str, str] = {}
