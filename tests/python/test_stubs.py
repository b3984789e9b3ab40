"""The typing stubs of shapeblend._core, shipped with py.typed in the package, name exactly what the built
module has, with the same parameters (names, order, keyword-only, defaults) and the same error classes."""
from __future__ import annotations

import ast
import builtins
from pathlib import Path

import pytest

from shapeblend import _core

STUB = Path(_core.__file__).with_name("_core.pyi")  # the installed copy, as the wheel ships it
MISSING = object()


def stub_tree() -> ast.Module:
    return ast.parse(STUB.read_text(encoding="utf-8"))


def stub_definitions(body) -> dict:
    """Public functions and classes of a module or class body (type aliases are not the module's names)."""
    return {node.name: node for node in body if isinstance(node, (ast.FunctionDef, ast.ClassDef))
            and not node.name.startswith("_") or isinstance(node, ast.FunctionDef) and node.name == "__init__"}


def is_property(node: ast.FunctionDef) -> bool:
    return any(isinstance(d, ast.Name) and d.id == "property" for d in node.decorator_list)


def stub_parameters(node: ast.FunctionDef) -> list:
    """[(name, keyword_only, default)] without self."""
    args = node.args
    positional = args.posonlyargs + args.args
    defaults = [MISSING] * (len(positional) - len(args.defaults)) + [ast.literal_eval(d) for d in args.defaults]
    out = [(a.arg, False, d) for a, d in zip(positional, defaults)]
    out += [(a.arg, True, MISSING if d is None else ast.literal_eval(d)) for a, d in zip(args.kwonlyargs, args.kw_defaults)]
    return [p for p in out if p[0] != "self"]


def split_top_level(text: str, separator: str) -> list[str]:
    """`text` split at `separator` characters outside brackets and quotes."""
    parts, depth, quote, start = [], 0, None, 0
    for i, c in enumerate(text):
        if quote:
            quote = None if c == quote else quote
        elif c in "'\"":
            quote = c
        elif c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
        elif c == separator and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [p.strip() for p in parts]


def runtime_parameters(function) -> list:
    """[(name, keyword_only, default)] from pybind11's signature line (the first line of the docstring)."""
    line = function.__doc__.splitlines()[0]
    inner = line[line.index("(") + 1:]
    depth = 1
    for i, c in enumerate(inner):
        depth += {"(": 1, ")": -1}.get(c, 0)
        if depth == 0:
            inner = inner[:i]
            break
    out, keyword_only = [], False
    for parameter in split_top_level(inner, ",") if inner.strip() else []:
        if parameter == "*":
            keyword_only = True
            continue
        name_and_type, *default = split_top_level(parameter, "=")
        name = name_and_type.split(":")[0].strip()
        out.append((name, keyword_only, ast.literal_eval(default[0]) if default else MISSING))
    return [p for p in out if p[0] != "self"]


def public_names(obj) -> set:
    return {name for name in vars(obj) if not name.startswith("_")}


def test_the_stub_and_the_typed_marker_are_installed_with_the_package():
    assert STUB.is_file()
    assert (STUB.parent / "py.typed").is_file()


def test_the_stub_names_exactly_the_module_names():
    assert set(stub_definitions(stub_tree().body)) == public_names(_core)


@pytest.mark.parametrize("name", sorted(n for n in public_names(_core) if callable(getattr(_core, n))
                                        and not isinstance(getattr(_core, n), type)))
def test_each_function_has_the_signature_of_the_module(name):
    node = stub_definitions(stub_tree().body)[name]
    assert stub_parameters(node) == runtime_parameters(getattr(_core, name))


CLASSES = sorted(n for n in public_names(_core) if isinstance(getattr(_core, n), type))


@pytest.mark.parametrize("name", CLASSES)
def test_each_class_has_the_members_and_bases_of_the_module(name):
    node = stub_definitions(stub_tree().body)[name]
    cls = getattr(_core, name)
    members = stub_definitions(node.body)
    members.pop("__init__", None)
    runtime = {m for m in public_names(cls)} if not issubclass(cls, BaseException) else set()
    assert set(members) == runtime
    for member, definition in members.items():
        attribute = vars(cls)[member]
        assert is_property(definition) == isinstance(attribute, property), member
        if not is_property(definition):
            assert stub_parameters(definition) == runtime_parameters(attribute), member
    if "__init__" in stub_definitions(node.body):
        assert stub_parameters(stub_definitions(node.body)["__init__"]) == runtime_parameters(cls.__init__)
    for base in node.bases:  # the stub's bases hold at run time (the errors: ValueError, RuntimeError, Error)
        base_class = getattr(_core, base.id, None) or getattr(builtins, base.id)
        assert issubclass(cls, base_class), (name, base.id)


def test_the_signature_reader_sees_a_broken_stub():
    """The comparison above is not vacuous: a renamed parameter or a changed default is caught."""
    good = runtime_parameters(_core.analyze)
    assert ("seed", True, 0) in good and good[0] == ("shape", False, MISSING)
    renamed = ast.parse("def analyze(shape, *, segmentation='given', parts=6): ...").body[0]
    assert stub_parameters(renamed) != good
