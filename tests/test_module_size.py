"""The design guide's size limits: no module over 400 lines and no function over 100 lines, the
numba kernels aside (a kernel is one compiled loop; splitting it would cost a call per node): a
module's kernels do not count towards its 400 lines, the rest of it does."""

import ast

from tests.conftest import ROOT

MODULE_LINES = 400
FUNCTION_LINES = 100


def _is_kernel(node: ast.AST) -> bool:
    """A function compiled by numba: decorated with ``njit`` / ``jit`` (bare, called or dotted)."""
    for deco in getattr(node, "decorator_list", ()):
        target = deco.func if isinstance(deco, ast.Call) else deco
        name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
        if name in {"njit", "jit"}:
            return True
    return False


def _modules():
    for path in sorted((ROOT / "tnapf_sim").rglob("*.py")):
        yield path.relative_to(ROOT), ast.parse(path.read_text(encoding="utf-8"))


def _lines_outside_kernels(tree: ast.Module) -> int:
    """The module's lines less those of its compiled functions (decorators included)."""
    total = tree.body[-1].end_lineno if tree.body else 0
    kernels = [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef) and _is_kernel(n)]
    first = {n: min([n.lineno, *(d.lineno for d in n.decorator_list)]) for n in kernels}
    return total - sum(n.end_lineno - first[n] + 1 for n in kernels)


def test_no_module_over_the_limit_but_the_kernels():
    over = [
        f"{path}: {_lines_outside_kernels(tree)} lines outside its kernels"
        for path, tree in _modules()
        if _lines_outside_kernels(tree) > MODULE_LINES
    ]
    assert not over, f"modules over {MODULE_LINES} lines: {over}"


def test_no_function_over_the_limit_but_the_kernels():
    over = [
        f"{path}:{node.lineno} {node.name}: {node.end_lineno - node.lineno + 1} lines"
        for path, tree in _modules()
        for node in ast.walk(tree)
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
        and node.end_lineno - node.lineno + 1 > FUNCTION_LINES
        and not _is_kernel(node)
    ]
    assert not over, f"functions over {FUNCTION_LINES} lines: {over}"


def test_the_size_check_sees_a_long_function_and_a_kernel():
    long_body = "\n".join(f"    x{i} = {i}" for i in range(FUNCTION_LINES))
    tree = ast.parse(
        f"import numba\n\ndef plain():\n{long_body}\n\n@numba.njit(cache=True)\ndef k():\n{long_body}\n"
    )
    plain, kernel = (n for n in tree.body if isinstance(n, ast.FunctionDef))
    assert plain.end_lineno - plain.lineno + 1 > FUNCTION_LINES and not _is_kernel(plain)
    assert _is_kernel(kernel)
    assert _lines_outside_kernels(tree) == tree.body[-1].end_lineno - (kernel.end_lineno - kernel.lineno + 2)
