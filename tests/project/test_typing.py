"""Type hints on the whole public API (issue 14): every function, method and property that a
public module lists in ``__all__`` (the modules of docs/build_api.py, the ones the API reference
documents) annotates each parameter and its return value. The type checker itself is
``./run typecheck`` (mypy over the packages, settings in pyproject.toml), which CI runs.
"""

from __future__ import annotations

import importlib
import inspect
import runpy
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MODULES = [name for name, _ in runpy.run_path(str(ROOT / "docs" / "build_api.py"))["MODULES"]]


def _public(module):
    names = getattr(module, "__all__", None)
    if names is None:
        names = [name for name, value in vars(module).items() if not name.startswith("_")
                 and (inspect.isfunction(value) or inspect.isclass(value))
                 and getattr(value, "__module__", "") == module.__name__]
    return [(name, getattr(module, name)) for name in names]


def _callables():
    seen = set()
    for module_name in MODULES:
        for name, value in _public(importlib.import_module(module_name)):
            if id(value) in seen:
                continue
            seen.add(id(value))
            if inspect.isfunction(value):
                yield f"{module_name}.{name}", value
            elif inspect.isclass(value):
                if "__init__" in vars(value) and not hasattr(value, "__dataclass_fields__"):
                    yield f"{module_name}.{name}.__init__", value.__init__
                for member_name, member in vars(value).items():
                    if member_name.startswith("_"):
                        continue
                    if isinstance(member, property):
                        member = member.fget
                    elif isinstance(member, (staticmethod, classmethod)):
                        member = member.__func__
                    if inspect.isfunction(member) and id(member) not in seen:
                        seen.add(id(member))
                        yield f"{module_name}.{name}.{member_name}", member


def _unannotated(function) -> list[str]:
    signature = inspect.signature(function)
    missing = [p.name for p in signature.parameters.values()
               if p.annotation is inspect.Parameter.empty and p.name not in ("self", "cls")]
    if signature.return_annotation is inspect.Signature.empty and function.__name__ != "__init__":
        missing.append("return")
    return missing


def test_every_public_function_is_annotated():
    missing = {name: gaps for name, function in _callables() if (gaps := _unannotated(function))}
    assert not missing, "\n".join(f"{name}: {', '.join(gaps)}" for name, gaps in missing.items())


def test_the_type_checker_is_configured_for_the_three_packages():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert set(config["tool"]["mypy"]["files"]) == {"tyre", "vehicle", "scenarios"}
    assert "typecheck" in config["project"]["optional-dependencies"]
    assert "docs" in config["project"]["optional-dependencies"]
    for package in ("tyre", "vehicle", "scenarios"):
        assert (ROOT / package / "py.typed").exists()


def test_the_aliases_are_documented_unions():
    import casadi
    import numpy as np

    from tyre import typing as aliases
    assert set(aliases.ArrayLike.__args__) == {float, np.ndarray, casadi.SX, casadi.MX, casadi.DM}
    assert set(aliases.__all__) <= set(vars(aliases))
