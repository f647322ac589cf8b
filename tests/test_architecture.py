"""The layering that DESIGN.md §3 states, checked on the source: who may import whom.

Read with the standard library's ast (module-level and function-level imports alike), so the
checks are independent of what happens to be imported at run time.
"""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def imported_modules(path: Path) -> set[str]:
    """Every module an ``import`` or ``from ... import`` in ``path`` names (resolved one level for ``from kernels import x``)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


def test_no_report_module_imports_kernels():
    """Figures and tables come through the simulation layer, never from a kernel directly."""
    offenders = {str(p.relative_to(ROOT)): sorted(m for m in imported_modules(p) if m.split(".")[0] == "kernels")
                 for p in (ROOT / "fragility").rglob("*.py") if "report" in str(p.relative_to(ROOT))}
    assert not {k: v for k, v in offenders.items() if v}


def test_no_two_kernel_modules_import_each_other():
    kernel_modules = {p.stem: p for p in (ROOT / "kernels").glob("*.py") if p.stem != "__init__"}
    edges = {name: {m.split(".")[1] for m in imported_modules(p) if m.startswith("kernels.")} & set(kernel_modules)
             for name, p in kernel_modules.items()}
    cycles = sorted((a, b) for a in edges for b in edges[a] if a < b and a in edges.get(b, set()))
    assert cycles == []


def test_kernels_know_nothing_of_pandas_or_fragility():
    for p in (ROOT / "kernels").glob("*.py"):
        roots = {m.split(".")[0] for m in imported_modules(p)}
        assert not roots & {"pandas", "fragility"}, p.name


def test_statistics_and_config_do_not_import_taichi():
    """Modules that run no kernel stay importable without Taichi (DESIGN.md §3)."""
    paths = [ROOT / "fragility" / name for name in ("config.py", "curves.py", "compare.py", "exceedance.py")]
    paths += sorted((ROOT / "fragility" / "stats").glob("*.py"))
    for p in paths:
        roots = {m.split(".")[0] for m in imported_modules(p)}
        assert not roots & {"taichi", "kernels"}, p.name
