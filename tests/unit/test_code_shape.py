"""The shape of the code, read from its source: functions of one job, rules that say what they pass, errors
that keep their cause, and logging instead of prints in the library.

- No library function over 60 lines or 8 parameters (numba kernels aside: they take scalars).
- No rule splats ``params``, ``input`` or ``output`` into a call, and no rule's ``run:`` block reads
  ``SETTINGS``: what a step uses is declared as the rule's ``params``, so Snakemake reruns it when it changes.
- A broad ``except`` (bare, ``Exception``, ``BaseException``) re-raises or logs the traceback.
- The library prints only where it reports to the user on purpose (the CLI, a step's progress line, the
  solver's progress); everything else goes through ``logging.getLogger(__name__)``.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "workflow" / "sloshopt"
RULE_FILES = [ROOT / "Snakefile", *sorted((ROOT / "workflow" / "rules").glob("*.smk"))]
MODULES = sorted(PACKAGE.rglob("*.py"))
MAX_LINES, MAX_PARAMS = 60, 8
PRINTS_ALLOWED = {"cli.py": None, "records.py": {"write_log"}, "run.py": {"_to_stderr"}, "offscreen.py": None}
"""Where the library prints on purpose (None: anywhere in the module; else the functions)."""


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def _is_kernel(node: ast.FunctionDef) -> bool:
    return any(re.search(r"\b(njit|jit|vectorize)\b", ast.unparse(d)) for d in node.decorator_list)


def _parameters(node: ast.FunctionDef) -> int:
    a = node.args
    names = [*a.posonlyargs, *a.args, *a.kwonlyargs]
    count = len(names) + (a.vararg is not None) + (a.kwarg is not None)
    return count - (bool(names) and names[0].arg in ("self", "cls"))


def long_functions(source: str) -> list[str]:
    """``name: N lines, P parameters`` of every function of ``source`` over the limits."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and not _is_kernel(node):
            lines, params = node.end_lineno - node.lineno + 1, _parameters(node)
            if lines > MAX_LINES or params > MAX_PARAMS:
                out.append(f"{node.name} (line {node.lineno}): {lines} lines, {params} parameters")
    return out


def _broad(handler: ast.ExceptHandler) -> bool:
    names = [handler.type] if not isinstance(handler.type, ast.Tuple) else handler.type.elts
    return handler.type is None or any(
        isinstance(n, ast.Name) and n.id in ("Exception", "BaseException") for n in names
    )


TRACEBACK_CALLS = ("format_exc", "print_exc", "format_exception", "print_exception")


def _keeps_traceback(body: list[ast.stmt], keepers: frozenset[str] = frozenset()) -> bool:
    """Whether ``body`` re-raises or keeps a traceback: ``logger.exception``, ``exc_info=``, the
    ``traceback`` module's formatters, or a call of one of the module's own functions that does (``keepers``)."""
    for node in ast.walk(ast.Module(body=body, type_ignores=[])):
        if isinstance(node, ast.Raise):
            return True
        if isinstance(node, ast.Call):
            name = ast.unparse(node.func)
            if name.endswith((".exception", *TRACEBACK_CALLS)) or name in keepers:
                return True
            if any(k.arg == "exc_info" for k in node.keywords):
                return True
    return False


def dropped_tracebacks(source: str) -> list[int]:
    """Lines of the broad ``except`` handlers of ``source`` that neither re-raise nor keep the traceback."""
    tree = ast.parse(source)
    functions = [n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]
    keepers = frozenset(f.name for f in functions if _keeps_traceback(f.body))
    handlers = [h for h in ast.walk(tree) if isinstance(h, ast.ExceptHandler) and _broad(h)]
    return [h.lineno for h in handlers if not _keeps_traceback(h.body, keepers)]


def _run_blocks(text: str) -> list[tuple[int, str]]:
    """(first line, text) of every ``run:`` block of a Snakemake file: the lines indented below ``run:``."""
    lines, blocks = text.splitlines(), []
    for k, line in enumerate(lines):
        if line.strip() == "run:":
            indent = len(line) - len(line.lstrip())
            body = []
            for nxt in lines[k + 1 :]:
                if nxt.strip() and len(nxt) - len(nxt.lstrip()) <= indent:
                    break
                body.append(nxt)
            blocks.append((k + 2, "\n".join(body)))
    return blocks


@pytest.mark.parametrize("path", MODULES, ids=_rel)
def test_no_function_over_60_lines_or_8_parameters(path):
    assert long_functions(path.read_text()) == []


def test_the_length_check_counts_lines_and_parameters_but_not_kernels():
    body = "\n".join(f"    x{k} = {k}" for k in range(60))
    source = f"def long():\n{body}\n\ndef wide(a, b, c, d, e, f, g, h, i):\n    pass\n\n@njit\ndef kernel():\n{body}\n"
    assert [r.split(" ")[0] for r in long_functions(source)] == ["long", "wide"]
    assert long_functions("class A:\n    def m(self, a, b, c, d, e, f, g, h):\n        pass\n") == []


@pytest.mark.parametrize("path", RULE_FILES, ids=_rel)
def test_rules_name_what_they_pass(path):
    text = path.read_text()
    assert re.findall(r"\*\*(?:params|input|output|wildcards)\b", text) == []
    settings_in_run = [line for line, block in _run_blocks(text) if re.search(r"\bSETTINGS\b", block)]
    assert settings_in_run == [], (
        f"{_rel(path)}: run blocks reading SETTINGS (declare it as params) at {settings_in_run}"
    )


def test_the_rule_check_finds_settings_in_a_run_block():
    text = (
        "rule a:\n    params:\n        x=SETTINGS.x,\n    run:\n        step(SETTINGS, params.x)\n\n"
        "rule b:\n    run:\n        ok()\n"
    )
    assert [line for line, block in _run_blocks(text) if "SETTINGS" in block] == [5]


@pytest.mark.parametrize("path", MODULES + [ROOT / "workflow" / "scripts" / "evaluate_individual.py"], ids=_rel)
def test_broad_excepts_keep_the_traceback(path):
    assert dropped_tracebacks(path.read_text()) == []


def test_the_except_check_tells_a_dropped_traceback_from_a_kept_one():
    dropped = "try:\n    f()\nexcept Exception as exc:\n    result = str(exc)\n"
    kept = "try:\n    f()\nexcept Exception:\n    logger.exception('f failed')\n"
    narrow = "try:\n    f()\nexcept ValueError as exc:\n    result = str(exc)\n"
    helper = "def keep(e):\n    log.error('x', exc_info=e)\n\ntry:\n    f()\nexcept Exception as e:\n    keep(e)\n"
    assert dropped_tracebacks(dropped) == [3]
    assert dropped_tracebacks(kept) == dropped_tracebacks(narrow) == dropped_tracebacks(helper) == []


def _prints(node: ast.AST, where: str = "") -> list[tuple[int, str]]:
    """(line, enclosing function's name) of every ``print`` call under ``node``."""
    out = []
    for child in ast.iter_child_nodes(node):
        inner = child.name if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)) else where
        if isinstance(child, ast.Call) and isinstance(child.func, ast.Name) and child.func.id == "print":
            out.append((child.lineno, where))
        out += _prints(child, inner)
    return out


def test_the_print_check_names_the_function():
    source = "def report():\n    print(1)\n\ndef other():\n    def inner():\n        print(2)\n"
    assert _prints(ast.parse(source)) == [(2, "report"), (6, "inner")]


@pytest.mark.parametrize("path", MODULES, ids=_rel)
def test_the_library_logs_instead_of_printing(path):
    allowed = PRINTS_ALLOWED.get(path.name, set())
    if allowed is None:
        return
    prints = [line for line, where in _prints(ast.parse(path.read_text())) if where not in allowed]
    assert prints == [], f"{_rel(path)}: print at lines {prints}; use logging.getLogger(__name__)"
    text = path.read_text()
    if "import logging" in text:
        assert "logging.getLogger(__name__)" in text
