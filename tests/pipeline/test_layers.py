"""Imports run down the layers (docs/architecture.md): no module imports one of a higher layer
or a sibling package of its own layer, no import cycle, and an import inside a function only
where LAZY says why. Every import statement counts, also those inside functions and
`if TYPE_CHECKING:` blocks."""

import ast
from pathlib import Path

import multilift

# Lowest first. A module belongs to the longest unit its dotted name starts with; it may import
# its own unit and any unit of a lower layer. Entry points are single modules.
LAYERS = (
    ("multilift", "multilift.constants", "multilift.console", "multilift.config_types",
     "multilift.hardware", "multilift.refusal", "multilift.markdown", "multilift.counts"),
    ("multilift.quiet",),  # the entry points' first import: third-party noise off
    ("multilift.sim",),
    ("multilift.control",),
    ("multilift.envs",),
    ("multilift.export",),  # the deployable policy files (network.json, weights.npz, ONNX)
    ("multilift.train", "multilift.baselines"),
    ("multilift.eval",),
    ("multilift.pipeline",),
    ("multilift.ablation", "multilift.tune"),
    ("multilift.report",),
    ("multilift.run", "multilift.run_guard", "multilift.bench", "multilift.eval.__main__",
     "multilift.report.__main__", "multilift.export.compute"),
)

# Imports inside functions that stay, and why: (importer, imported) -> reason.
# A listed import runs when its function is called, after every module has loaded, so it is
# left out of the cycle check.
LAZY = {
    ("multilift.envs", "multilift.envs.env"):
        "make_env loads brax and MJX only once the config is valid; the package imports no JAX",
    ("multilift.envs", "multilift.envs.variants"):
        "env_config names a bad number before the registries (JAX) load; the package imports none",
    ("multilift.eval.controllers", "multilift.baselines.nmpc"):
        "CasADi loads only where the NMPC is built: training, policy evaluation and the "
        "benchmarks run on the GPU host, which has no CasADi",
}

ROOT = Path(multilift.__file__).resolve().parent


def module_names(root: Path = ROOT) -> dict[str, Path]:
    """{dotted module name: file} of every module of the package under root."""
    names = {}
    for path in root.rglob("*.py"):
        parts = path.relative_to(root.parent).with_suffix("").parts
        names[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return names


def _walk(node: ast.AST, inside_function: bool = False):
    """(import node, whether it sits inside a function) of every import under node."""
    for child in ast.iter_child_nodes(node):
        if isinstance(child, ast.Import | ast.ImportFrom):
            yield child, inside_function
        nested = inside_function or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef)
        yield from _walk(child, nested)


def imports(name: str, path: Path, modules: dict[str, Path]) -> list[tuple[str, bool, int]]:
    """(imported multilift module, inside a function, line) of every import in one module."""
    found = []
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node, lazy in _walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        else:
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([node.module] if node.module else [])])
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base
                       for a in node.names]
        found += [(t, lazy, node.lineno) for t in targets if t.split(".")[0] == "multilift"]
    return found


def unit_of(name: str) -> tuple[int, str]:
    """(layer index, unit) of a module; KeyError for a module no layer holds."""
    best = None
    for index, units in enumerate(LAYERS):
        for unit in units:
            inside = name == unit or (unit != "multilift" and name.startswith(unit + "."))
            if inside and (best is None or len(unit) > len(best[1])):
                best = (index, unit)
    if best is None:
        raise KeyError(f"{name} is in no layer of LAYERS: place it there")
    return best


def violations(root: Path = ROOT) -> list[str]:
    """Every upward or sideways import, import cycle and unlisted lazy import under root."""
    modules = module_names(root)
    problems, graph = [], {}
    for name, path in sorted(modules.items()):
        layer, unit = unit_of(name)
        graph[name] = set()
        for target, lazy, line in imports(name, path, modules):
            if (name, target) not in LAZY:
                graph[name].add(target)
            where = f"{path.relative_to(root.parent)}:{line}"
            target_layer, target_unit = unit_of(target)
            if target_unit != unit and target_layer >= layer:
                way = "up" if target_layer > layer else "sideways"
                problems.append(f"{where}: {name} ({unit}) imports {target} ({target_unit}), "
                                f"{way} the layers")
            if lazy and (name, target) not in LAZY:
                problems.append(f"{where}: {name} imports {target} inside a function")
    problems += [f"import cycle among {', '.join(group)}" for group in cycles(graph)]
    return problems


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected groups of more than one module (Tarjan), each sorted."""
    index, low, on_stack, stack, groups = {}, {}, set(), [], []

    def visit(node):
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in graph.get(node, ()):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            group = []
            while not group or group[-1] != node:
                group.append(stack.pop())
                on_stack.discard(group[-1])
            if len(group) > 1:
                groups.append(sorted(group))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return sorted(groups)


def test_imports_run_down_the_layers_without_cycles():
    assert violations() == []


def test_the_check_finds_an_upward_import_a_cycle_and_a_lazy_import(tmp_path):
    """A synthetic package: eval imports the pipeline at the top, the pipeline eval inside a
    function."""
    package = tmp_path / "multilift"
    (package / "eval").mkdir(parents=True)
    (package / "pipeline").mkdir()
    for init in (package, package / "eval", package / "pipeline"):
        (init / "__init__.py").write_text("")
    (package / "eval" / "harness.py").write_text("from multilift.pipeline import layout\n")
    (package / "pipeline" / "layout.py").write_text(
        "def f():\n    from multilift.eval import harness\n")
    found = violations(package)
    assert any("multilift.eval.harness (multilift.eval) imports multilift.pipeline.layout "
               "(multilift.pipeline), up the layers" in p for p in found), found
    assert any("multilift.pipeline.layout imports multilift.eval.harness inside a function"
               in p for p in found), found
    assert "import cycle among multilift.eval.harness, multilift.pipeline.layout" in found
