"""Optional dependencies, imported where they are used: one helper, one message.

``require("ompl.geometric", "plan", "the witness planner")`` returns the module, or raises
:class:`~nopath.errors.InputError` (which the CLI prints as one line, exit status 2) naming
what needs it and the extra that installs it::

    the witness planner needs OMPL, which is not installed: install it with: pip install
    'nopath[plan]'
"""

from __future__ import annotations

import importlib.util
import sys
from types import ModuleType

from nopath.errors import InputError

#: How messages name a module whose import name is not what people call it.
_NAMES = {
    "sklearn": "scikit-learn",
    "ompl": "OMPL",
    "scipy": "SciPy",
    "distributed": "Dask's distributed scheduler",
}


def install_hint(extra: str) -> str:
    """The install command of an extra, as every message writes it."""
    return f"install it with: pip install 'nopath[{extra}]'"


def missing_message(module: str, extra: str, what: str | None = None) -> str:
    """The message of a missing optional dependency (``what`` needs ``module``)."""
    return f"{_who(module, what)}, which is not installed: {install_hint(extra)}"


def _who(module: str, what: str | None) -> str:
    top = module.split(".", 1)[0]
    name = _NAMES.get(top, top)
    return f"{what} needs {name}" if what else name


def available(module: str) -> bool:
    """True when ``module`` (a top-level name) is installed, without importing it."""
    return importlib.util.find_spec(module) is not None


def require(
    module: str, extra: str, what: str | None = None, alternative: str | None = None
) -> ModuleType:
    """Import ``module`` (a dotted name), or raise InputError naming the extra to install.

    A module that is installed but fails to import (a broken install, a missing shared
    library) gets its own message with the ImportError's text, so its cause stays visible.
    ``alternative`` is appended as a way to do without it.
    """
    try:
        __import__(module)  # through builtins.__import__, so that tests can hide a module
    except ImportError as exc:
        missing = isinstance(exc, ModuleNotFoundError) and (
            exc.name is None or module == exc.name or module.startswith(exc.name + ".")
        )
        text = (
            missing_message(module, extra, what)
            if missing
            else f"{_who(module, what)}, which cannot be imported ({type(exc).__name__}: "
            f"{exc}): {install_hint(extra)}"
        )
        if alternative:
            text += f" (or {alternative})"
        raise InputError(text) from None
    return sys.modules[module]
