"""The optional-dependency helper: the module when installed, else one InputError naming the
extra, which the CLI prints as one line."""

from __future__ import annotations

import builtins
import sys

import pytest

from nopath._optional import available, install_hint, missing_message, require
from nopath.errors import InputError


def test_require_returns_the_module_itself():
    import json
    import json.decoder

    assert require("json", "x") is json
    assert require("json.decoder", "x") is json.decoder
    assert available("json") and not available("no_such_module_nopath")


def test_a_missing_module_names_what_needs_it_and_the_extra():
    with pytest.raises(InputError) as exc:
        require("no_such_module_nopath.sub", "plan", "the witness planner")
    msg = str(exc.value)
    assert msg == missing_message("no_such_module_nopath", "plan", "the witness planner")
    assert msg.startswith("the witness planner needs no_such_module_nopath, which is not")
    assert msg.endswith("install it with: pip install 'nopath[plan]'")
    assert install_hint("plan") in msg
    assert isinstance(exc.value, ValueError)  # InputError, as the CLI expects


def test_a_hidden_module_counts_as_missing(monkeypatch):
    monkeypatch.setitem(sys.modules, "colorsys", None)  # how the other tests hide an extra
    with pytest.raises(InputError, match=r"needs colorsys, which is not installed.*nopath\[x\]"):
        require("colorsys", "x", "a test", alternative="do without")
    with pytest.raises(InputError, match=r"\(or do without\)$"):
        require("colorsys", "x", "a test", alternative="do without")


def test_a_module_that_fails_inside_says_why(monkeypatch):
    real_import = builtins.__import__

    def broken(name, *args, **kwargs):
        if name == "colorsys":
            raise ImportError("libfoo.so: cannot open shared object file")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", broken)
    with pytest.raises(InputError) as exc:
        require("colorsys", "x", "a test")
    msg = str(exc.value)
    assert "cannot be imported (ImportError: libfoo.so" in msg
    assert msg.endswith(install_hint("x"))


def test_a_missing_dependency_of_an_installed_module_is_not_blamed_on_it(monkeypatch):
    real_import = builtins.__import__

    def broken(name, *args, **kwargs):
        if name == "colorsys":
            raise ModuleNotFoundError("No module named 'libdep'", name="libdep")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", broken)
    with pytest.raises(InputError, match=r"cannot be imported \(ModuleNotFoundError: .*libdep"):
        require("colorsys", "x")
