"""What a fresh machine needs is what pyproject.toml declares: every module imports, and every
import anywhere in the project (also inside functions) comes from a declared distribution."""

from __future__ import annotations

import ast
import importlib
import importlib.metadata
import pathlib
import pkgutil
import re
import sys

import pytest

import biped_slope_env

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    tomllib = pytest.importorskip("tomli")

ROOT = pathlib.Path(__file__).resolve().parents[1]
# the project's own top-level names (the package, the harness, and scripts importing siblings)
LOCAL = {"biped_slope_env", "agents", "train", "evaluate", "sweep", "conftest",
         *(p.stem for p in ROOT.glob("benchmarks/*.py"))}
SOURCES = sorted([*ROOT.glob("biped_slope_env/**/*.py"), *ROOT.glob("agents/**/*.py"),
                  *ROOT.glob("benchmarks/*.py"), *ROOT.glob("tests/*.py"), ROOT / "train.py",
                  ROOT / "evaluate.py", ROOT / "sweep.py"])


def _modules() -> list[str]:
    pkg = [m.name for m in pkgutil.walk_packages(biped_slope_env.__path__, "biped_slope_env.")]
    agents = sorted(".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
                    for p in (ROOT / "agents").rglob("*.py") if p.name != "__main__.py")
    return ["biped_slope_env", *pkg, *agents, "train", "evaluate", "sweep"]


@pytest.mark.parametrize("name", _modules())
def test_every_module_imports(name):
    importlib.import_module(name)


def _norm(dist: str) -> str:
    return re.sub(r"[-_.]+", "-", dist).lower()


def _declared() -> set[str]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    reqs = list(project["dependencies"])
    for extra in project.get("optional-dependencies", {}).values():
        reqs += extra
    return {_norm(re.match(r"[A-Za-z0-9_.\-]+", r).group(0)) for r in reqs}


def _imported_top_level(path: pathlib.Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def test_every_import_is_a_declared_dependency():
    declared = _declared()
    dists = importlib.metadata.packages_distributions()
    problems = []
    for path in SOURCES:
        for name in sorted(_imported_top_level(path) - LOCAL - set(sys.stdlib_module_names)):
            found = {_norm(d) for d in dists.get(name, [])}
            if not found:
                problems.append(f"{path.relative_to(ROOT)}: imports {name}, which no installed "
                                "distribution provides")
            elif not found & declared:
                problems.append(f"{path.relative_to(ROOT)}: imports {name} (from "
                                f"{', '.join(sorted(found))}), not declared in pyproject.toml")
    assert not problems, "\n".join(problems)
