"""Test-suite settings.

Hypothesis runs derandomized (a fixed example sequence per test), so CI gives the same
verdict on every run; run ``pytest --hypothesis-seed=random`` (or ``-p hypothesis
--hypothesis-profile=explore``) to search new examples.

The test run writes nothing into the checkout: Hypothesis keeps no example database and its
other storage (character maps, constants cache), and numba's compiled-function cache, go to a
folder under the system's temporary directory (``HYPOTHESIS_STORAGE_DIRECTORY`` and
``NUMBA_CACHE_DIR`` when set take precedence).  Both are set here, before the test modules
import numba through magrobust.
"""

import os
import sys
import tempfile
from pathlib import Path

_SCRATCH = (
    Path(tempfile.gettempdir())
    / f"magrobust-tests-{os.getuid() if hasattr(os, 'getuid') else 'user'}"
)
os.environ.setdefault("NUMBA_CACHE_DIR", str(_SCRATCH / "numba"))
os.environ.setdefault("HYPOTHESIS_STORAGE_DIRECTORY", str(_SCRATCH / "hypothesis"))
if "numba" in sys.modules:  # imported by a plugin before this file: point its config too
    sys.modules["numba"].config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]

from hypothesis import settings  # noqa: E402
from hypothesis.configuration import set_hypothesis_home_dir  # noqa: E402

set_hypothesis_home_dir(os.environ["HYPOTHESIS_STORAGE_DIRECTORY"])
settings.register_profile("ci", derandomize=True, print_blob=True, database=None)
settings.register_profile("explore", derandomize=False, print_blob=True, database=None)
settings.load_profile("ci")


import pytest  # noqa: E402


@pytest.fixture
def no_long_computation(monkeypatch):
    """Fail the test if the code reaches synthesis or the truth model.

    Bad input must be refused before any long computation (issue 13 D); this checks it by
    what is reached, not by a wall-clock limit that depends on the machine's load.
    """

    def reached(name):
        def refuse(*args, **kwargs):
            pytest.fail(f"bad input reached {name} before it was refused")

        return refuse

    import magrobust.pipeline.synthesis_stage as stage
    import magrobust.sim as sim

    for name in ("hinfsyn", "musyn"):
        monkeypatch.setattr(stage, name, reached(name))
    monkeypatch.setattr(sim, "simulate", reached("the truth model (simulate)"))
