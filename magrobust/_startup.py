"""Ctrl-C while the ``magrobust`` command is still importing: one line and exit 130.

The command's own handler (:func:`magrobust.cli.main`) takes over once the imports are done;
before that a KeyboardInterrupt would end in a traceback of the import machinery.  The hook
is installed only when the running program is the ``magrobust`` command (the console script
or ``python -m magrobust...``), never for a library user's script or an interactive session.
"""

from __future__ import annotations

import itertools
import os
import sys

__all__ = ["install_interrupt_hook"]


def _running_the_command() -> bool:
    if os.path.basename(sys.argv[0] if sys.argv else "") in ("magrobust", "magrobust.exe"):
        return True
    argv = list(getattr(sys, "orig_argv", ()))
    return any(
        flag == "-m" and module.split(".")[0] == "magrobust"
        for flag, module in itertools.pairwise(argv)
    )


def _hook(kind, value, traceback):
    if issubclass(kind, KeyboardInterrupt):
        print("magrobust: error: interrupted", file=sys.stderr, flush=True)
        os._exit(130)
    sys.__excepthook__(kind, value, traceback)


def install_interrupt_hook() -> None:
    """Make an uncaught KeyboardInterrupt one line on stderr when running the command."""
    if _running_the_command() and sys.excepthook is sys.__excepthook__:
        sys.excepthook = _hook
