"""The tree's shape: data flows one way, the product stands apart from its research record, and
what the docs show and the models name is there."""

from __future__ import annotations

import ast
import pathlib
import re
import subprocess

import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
# development-process words that have no place in the tree: name a commit and a date instead
PROCESS = re.compile(r"\bissue[\s_-]*#?\d+|\bsession[\s_-]*\d+|\b(last|this|next) session\b"
                     r"|\bthe note\b", re.IGNORECASE)


def _tracked() -> list[pathlib.Path]:
    out = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout.split()
    return [ROOT / p for p in out if (ROOT / p).is_file()]


def _product_modules() -> dict[str, pathlib.Path]:
    mods = {}
    for root in ("biped_slope_env", "agents"):
        for p in (ROOT / root).rglob("*.py"):
            name = ".".join(p.relative_to(ROOT).with_suffix("").parts)
            mods[name.removesuffix(".__init__")] = p
    for name in ("train", "evaluate", "sweep"):
        mods[name] = ROOT / f"{name}.py"
    return mods


def _imports(path: pathlib.Path, module: str, is_package: bool) -> set[str]:
    """Every module ``path`` imports (absolute names, relative ones resolved)."""
    pkg = module if is_package else module.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")[:len(pkg.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            out.add(target)
            out |= {f"{target}.{a.name}" for a in node.names}
    return out


def test_the_import_graph_has_no_circles():
    mods = _product_modules()
    edges = {m: {t for t in _imports(p, m, p.name == "__init__.py") if t in mods and t != m}
             for m, p in mods.items()}
    index, low, stack, on, cycles = {}, {}, [], set(), []

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    assert cycles == []


IMPORTERS = {"spec_from_file_location", "import_module", "run_path", "__import__", "insert",
             "append", "exec"}  # what could load code from a path or a name


def _callee(call: ast.Call) -> str:
    f = call.func
    return f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""


def test_the_product_imports_nothing_from_the_record():
    """The package, the command lines, the benchmarks and the tests stand without
    ``experiments/``: no import of it, and no path into it handed to an importer."""
    sources = [p for p in _tracked() if p.suffix == ".py"
               and not p.relative_to(ROOT).parts[0] == "experiments"]
    offenders = []
    for path in sources:
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                    [node.module or ""]
                if any(n.split(".")[0] == "experiments" for n in names):
                    offenders.append(f"{path.relative_to(ROOT)}:{node.lineno}")
            elif isinstance(node, ast.Call) and _callee(node) in IMPORTERS and any(
                    isinstance(a, ast.Constant) and isinstance(a.value, str)
                    and "experiments" in a.value for a in node.args):
                offenders.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert offenders == []


def test_no_word_of_the_development_process_in_the_tree():
    hits = []
    for path in _tracked():
        try:
            text = path.read_text()
        except (UnicodeDecodeError, OSError):
            continue  # binary
        for i, line in enumerate(text.splitlines(), 1):
            if PROCESS.search(line):
                hits.append(f"{path.relative_to(ROOT)}:{i}: {line.strip()[:80]}")
    assert hits == []


def test_the_readme_is_a_manual_of_at_most_250_lines():
    assert len((ROOT / "README.md").read_text().splitlines()) <= 250


def test_every_figure_is_shown_by_some_page_and_every_link_resolves():
    pages = [p for p in _tracked() if p.suffix == ".md"]
    shown, broken = set(), []
    for page in pages:
        for target in re.findall(r"\]\(([^)#\s]+)", page.read_text()):
            if re.match(r"[a-z]+://", target):
                continue
            path = (page.parent / target).resolve()
            if not path.exists():
                broken.append(f"{page.relative_to(ROOT)} -> {target}")
            shown.add(path)
    figures = {p.resolve() for p in _tracked() if p.suffix == ".png"}
    assert broken == []
    assert sorted(str(p.relative_to(ROOT)) for p in figures - shown) == []


def _paths_in(obj):
    if isinstance(obj, dict):
        for v in obj.values():
            yield from _paths_in(v)
    elif isinstance(obj, list):
        for v in obj:
            yield from _paths_in(v)
    elif isinstance(obj, str) and re.match(r"(models|agents|docs)/\S+$", obj):
        yield obj


@pytest.mark.parametrize("config", sorted(ROOT.glob("models/**/config.yml")),
                         ids=lambda p: str(p.relative_to(ROOT).parent))
def test_every_path_a_shipped_model_names_resolves(config):
    """A shipped run's ``config.yml`` names its config, its parent and its base gains by paths
    in this tree; each exists, and its command trains it again with this tree's train.py."""
    recorded = yaml.safe_load(config.read_text())
    paths = sorted(set(_paths_in(recorded)) - {str(config.parent.relative_to(ROOT))})
    assert paths and [p for p in paths if not (ROOT / p).exists()] == []
    assert recorded["command"].startswith("python train.py --config agents/configs/")
