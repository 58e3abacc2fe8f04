"""The type stubs (cavoid/_native.pyi) describe the extension as built: every function's
parameters, their kinds and defaults, and every Scenario method."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import cavoid
from cavoid import _native

STUB = Path(cavoid.__file__).with_name("_native.pyi")


def stub_functions():
    tree = ast.parse(STUB.read_text())
    funcs = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    return funcs, classes


def params(fn: ast.FunctionDef):
    a = fn.args
    out = [(p.arg, "positional", None) for p in a.args]
    for p, d in zip(a.kwonlyargs, a.kw_defaults):
        out.append((p.arg, "keyword", None if d is None else ast.literal_eval(d)))
    return out


def test_every_native_function_matches_its_stub():
    funcs, _ = stub_functions()
    native = {n for n in dir(_native) if callable(getattr(_native, n)) and not n[0].isupper() and not n.startswith("_")}
    assert native == set(funcs), native ^ set(funcs)
    for name, fn in funcs.items():
        sig = inspect.signature(getattr(_native, name))
        got = []
        for p in sig.parameters.values():
            if p.kind == p.KEYWORD_ONLY:
                d = None if p.default is inspect.Parameter.empty else p.default
                got.append((p.name, "keyword", d))
            else:
                got.append((p.name, "positional", None))
        want = params(fn)
        # pyo3 writes a default it cannot render (Some(1), a constant) as `...`.
        want = [
            (n, k, d) if g[2] is not Ellipsis else (n, k, Ellipsis)
            for (n, k, d), g in zip(want, got)
        ]
        assert got == want, name


def test_scenario_methods_match_the_stub():
    _, classes = stub_functions()
    stub = {n.name for n in classes["Scenario"].body if isinstance(n, ast.FunctionDef)}
    native = {n for n in dir(_native.Scenario) if not n.startswith("_")}
    assert native == stub, native ^ stub


def test_the_wrappers_take_the_native_options():
    # Each documented wrapper passes every option of its native function through.
    for name in ["simulate", "certify", "falsify", "bracket", "validate"]:
        native = list(inspect.signature(getattr(_native, name)).parameters)[1:]
        wrapper = list(inspect.signature(getattr(cavoid, name)).parameters)[1:]
        assert native == wrapper, name


def test_the_wrappers_defaults_are_the_native_defaults():
    for name in ["simulate", "certify", "falsify", "bracket", "validate"]:
        native = inspect.signature(getattr(_native, name)).parameters
        wrapper = inspect.signature(getattr(cavoid, name)).parameters
        for p, w in list(wrapper.items())[1:]:
            n = native[p].default
            if n is Ellipsis or n is inspect.Parameter.empty:
                continue
            assert w.default == n, (name, p, w.default, n)
    # The two defaults pyo3 cannot show, by value.
    assert inspect.signature(cavoid.simulate).parameters["record_every"].default == 1
    assert inspect.signature(cavoid.bracket).parameters["time_limit"].default == 10.0
