"""The layering that docs/design.md §3 states, checked on the source: who may import whom.

Read with the standard library's ast (module-level and function-level imports alike), so the
checks are independent of what happens to be imported at run time.
"""

import ast
import re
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
    """Modules that run no kernel stay importable without Taichi (docs/design.md §3)."""
    paths = [ROOT / "fragility" / "campaign" / name for name in ("config.py", "cases.py", "schema.py", "store.py")]
    paths += sorted((ROOT / "fragility" / "stats").glob("*.py"))
    paths += sorted((ROOT / "fragility" / "report").glob("*.py"))
    for p in paths:
        roots = {m.split(".")[0] for m in imported_modules(p)}
        assert not roots & {"taichi", "kernels"}, p.name


def test_at_most_eight_loose_modules_in_the_package():
    """The package is grouped by stage; only cross-cutting helpers sit at its top (ARCHITECTURE.md)."""
    loose = sorted(p.name for p in (ROOT / "fragility").glob("*.py") if p.name not in ("__init__.py", "__main__.py"))
    assert len(loose) <= 8, loose


def test_no_function_longer_than_120_lines():
    """A function is a stage a reader can hold in their head (the project's style rule)."""
    long = []
    for top in ("fragility", "kernels"):
        for p in sorted((ROOT / top).rglob("*.py")):
            for node in ast.walk(ast.parse(p.read_text(encoding="utf-8"))):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    length = node.end_lineno - node.lineno + 1
                    if length > 120:
                        long.append(f"{p.relative_to(ROOT)}:{node.name} ({length} lines)")
    assert long == []


def test_one_gravity_constant():
    """g is written once (fragility/units.py, 9.80665 m/s², 3rd CGPM 1901): no other module of the
    package or the kernels holds a literal near 9.81, so PGA in g and the vehicle's weight agree."""
    holders = []
    for top in ("fragility", "kernels"):
        for p in sorted((ROOT / top).rglob("*.py")):
            for node in ast.walk(ast.parse(p.read_text(encoding="utf-8"))):
                if isinstance(node, ast.Constant) and isinstance(node.value, float) and round(node.value, 2) in (9.8, 9.81):
                    holders.append(f"{p.relative_to(ROOT)}:{node.lineno}")
    assert [h.split(":")[0] for h in holders] == ["fragility/units.py"], holders


def test_every_cited_project_document_is_in_the_repository():
    """Docstrings, comments and parameter files cite the project's own documents (docs/*.md,
    ARCHITECTURE.md, README.md) — never a file outside the repository."""
    cited, outside = set(), []
    pattern = re.compile(r"(?<![\w/.])(docs/\w+\.md|[A-Z][A-Z_]*\.md)\b")  # docs/x.md, README.md, DESIGN.md
    for top in ("fragility", "kernels", "tests", "benchmarks", "ground_motions", "campaigns"):
        for p in sorted((ROOT / top).rglob("*")):
            if p.suffix not in (".py", ".json", ".toml", ".md") or ".venv" in p.parts or p == Path(__file__).resolve():
                continue  # (this file names the outside paths it looks for)
            text = p.read_text(encoding="utf-8")
            if "../shared" in text or "shared/reference" in text or "physics_facts" in text:
                outside.append(str(p.relative_to(ROOT)))
            cited.update(pattern.findall(text))
    assert outside == []
    missing = sorted(name for name in cited if not (ROOT / name).exists()
                     and not any((ROOT / d / name).exists() for d in ("docs", "ground_motions", "tests/data/records")))
    assert missing == []
