"""Every public function and method of ``cosim`` and ``fmus`` is fully annotated.

Public: a function, method or property whose name does not start with ``_`` (dunder methods
such as ``__init__`` included), defined at a module's top level or in a class body, of any
class. Fully annotated: every parameter (``self``/``cls`` of a method aside, ``*args`` and
``**kwargs`` included) and the return. mypy checks the packages listed in ``[tool.mypy] files``
in full; this test keeps the rest from gaining unannotated public functions.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("cosim", "fmus")


def _is_public(name: str) -> bool:
    return not name.startswith("_") or (name.startswith("__") and name.endswith("__"))


def _missing(function: ast.FunctionDef | ast.AsyncFunctionDef, is_method: bool) -> list[str]:
    args = function.args
    positional = args.posonlyargs + args.args
    missing = [
        a.arg
        for i, a in enumerate(positional + args.kwonlyargs)
        if a.annotation is None and not (is_method and i == 0 and a.arg in ("self", "cls"))
    ]
    missing += [f"*{a.arg}" for a in (args.vararg, args.kwarg) if a is not None and a.annotation is None]
    if function.returns is None:
        missing.append("return")
    return missing


def _public_functions(tree: ast.Module) -> list[tuple[ast.FunctionDef | ast.AsyncFunctionDef, bool]]:
    """``(function, is_method)`` of the module's top-level functions and every class's methods
    (classes nested in classes too); functions nested in functions are not public."""
    found = []

    def visit(node: ast.AST, in_class: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                if _is_public(child.name):
                    found.append((child, in_class))
            elif isinstance(child, ast.ClassDef):
                visit(child, True)
            elif isinstance(child, (ast.If, ast.Try)):  # definitions under `if TYPE_CHECKING:`, `try:`
                visit(child, in_class)

    visit(tree, False)
    return found


def _modules() -> list[Path]:
    return sorted(p for package in PACKAGES for p in (ROOT / package).rglob("*.py"))


def test_every_public_function_is_fully_annotated() -> None:
    problems = []
    for path in _modules():
        relative = path.relative_to(ROOT).as_posix()
        for function, is_method in _public_functions(ast.parse(path.read_text(encoding="utf-8"))):
            missing = _missing(function, is_method)
            if missing:
                problems.append(f"{relative}:{function.lineno} {function.name}: no annotation for {', '.join(missing)}")
    assert not problems, "public functions without full type hints:\n" + "\n".join(problems)


def test_the_walk_sees_what_it_must() -> None:
    """The checker itself: it reports a missing parameter, return, ``*args``/``**kwargs``, and skips
    ``self``, private names and functions nested in functions."""
    tree = ast.parse(
        "def f(a, b: int) -> None: ...\n"
        "def g(a: int): ...\n"
        "def _private(a): ...\n"
        "class C:\n"
        "    def m(self, *args, **kwargs) -> None: ...\n"
        "    def __init__(self, x: int): ...\n"
        "    def ok(self) -> int:\n"
        "        def inner(y): ...\n"
        "        return 0\n"
    )
    report = {f.name: _missing(f, m) for f, m in _public_functions(tree)}
    assert report == {
        "f": ["a"],
        "g": ["return"],
        "m": ["*args", "*kwargs"],
        "__init__": ["return"],
        "ok": [],
    }
