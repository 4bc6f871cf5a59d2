"""The three floors of the house: no import runs upward, and reference stays numpy/scipy only."""
import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = {
    "reference": {"pybullet", "pybullet_data", "gymnasium", "gym", "torch", "stable_baselines3", "biped_envs", "train"},
    "biped_envs": {"torch", "stable_baselines3", "train"},
    "train": set(),
}


def _imports(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module.split(".")[0]


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_no_upward_or_forbidden_import_in_source(package):
    files = sorted((ROOT / package).rglob("*.py"))
    assert files, package
    offenders = [(str(f.relative_to(ROOT)), m) for f in files for m in _imports(f) if m in FORBIDDEN[package]]
    assert offenders == []


def test_importing_reference_loads_no_simulator_or_learning_library():
    code = ("import sys, reference, reference.robots, reference.kinematics, reference.robots.urdf;"
            "import reference.dynamics, reference.optimal, reference.gait;"
            "from reference.robots import get_robot;"
            "[get_robot(n).urdf() for n in ('spejbl', 'planar7', 'dany_walker')];"
            "reference.dynamics.impact('spejbl', [0.0] * 12, [0.1] * 12);"
            "bad = sorted(m for m in sys.modules if m.split('.')[0] in "
            "{'pybullet', 'gymnasium', 'torch', 'stable_baselines3', 'biped_envs', 'train'});"
            "print(','.join(bad))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == ""


# ----------------------------------------------------------------------------- layers inside reference
REFERENCE_LAYERS = (
    ("reference.spatial", "reference.errors"),
    ("reference.robots",),
    ("reference.validation", "reference.chain", "reference.kinematics"),
    ("reference.dynamics",),
    ("reference.gait", "reference.pose_tasks", "reference.sway", "reference.plotting"),
    ("reference.task_space",),
    ("reference.optimal", "reference.lipm", "reference.cubic"),
    ("reference", "reference.optimal.figures", "reference.optimal.sweep", "reference.optimal.__main__",
     "reference.lipm.figures", "reference.cubic.figures", "reference.robots.__main__"),
)
"""Floor 1's layers, lowest first: a module may import from its own layer and the ones below, never from
a higher one. 0 frame maths and the project's exceptions; 1 the robot descriptions (data: they build
themselves without any algorithm); 2 argument checks, the chain's constant arrays and the kinematics;
3 the dynamics; 4 the reference-gait interface, the shared pose tasks (hip centre, torso, swing foot),
the lateral sway and the plotting toolkit; 5 the task-space machinery (IK, Hermite tables, load split,
TaskSpaceGait); 6 the planners; 7 figures, command lines, sweeps and the package door. An entry names a
module or a package (then all of it, unless a longer entry names a part); ``reference`` itself names
only ``reference/__init__.py``."""



def module_files(root: Path, package: str = "reference") -> dict:
    """{dotted module name: path} of every module of ``package`` under ``root`` (a package is its
    ``__init__``)."""
    out = {}
    for path in sorted((root / package).rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def _ancestors(name: str) -> list:
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def import_statements(name: str, path: Path, modules: dict) -> list:
    """(imported module, names, enclosing function) of every import statement of module ``name`` of
    ``modules`` that imports from the same top package: at module level or inside a function (its
    qualified name, else None), absolute or relative; ``from p import x`` imports module ``p.x`` when that
    is a module, else ``p``."""
    top = next(iter(modules)).split(".")[0]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []

    def visit(node, scope):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            scope = scope + (node.name,)
        if isinstance(node, ast.Import):
            out.extend((alias.name, (), ".".join(scope) or None) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            for alias in node.names:
                target = f"{module}.{alias.name}" if f"{module}.{alias.name}" in modules else module
                out.append((target, (alias.name,), ".".join(scope) or None))
        for child in ast.iter_child_nodes(node):
            visit(child, scope)

    visit(ast.parse(path.read_text(encoding="utf-8")), ())
    out = [s for s in out if s[0] == top or s[0].startswith(top + ".")]
    unknown = sorted({s[0] for s in out if s[0] not in modules})
    if unknown:
        raise ValueError(f"{name} imports {unknown}, which are not modules of {top}")
    return out


def imported_modules(name: str, path: Path, modules: dict, allowed=()) -> set:
    """The modules of ``modules`` that importing and running ``name`` loads (its import statements but
    those in ``allowed``: (importer, function, module, names)). Importing ``a.b.c`` also runs the packages
    ``a.b`` and ``a``; those that are not ``name``'s own packages (already running when ``name`` runs)
    count too."""
    targets = {t for t, names, scope in import_statements(name, path, modules)
               if (name, scope, t, names) not in allowed}
    own = set(_ancestors(name))
    loaded = set(targets)
    for t in targets:
        loaded.update(a for a in _ancestors(t) if a not in own)
    loaded.discard(name)
    return loaded


def import_graph(root: Path = ROOT, package: str = "reference", allowed=()) -> dict:
    """{module: set of modules it imports} over ``package``, without the ``allowed`` import statements."""
    modules = module_files(root, package)
    return {name: imported_modules(name, path, modules, allowed) for name, path in modules.items()}


def layer_of(name: str, layers=REFERENCE_LAYERS) -> int:
    """Index of the layer of module ``name``: its longest matching entry (None: no entry)."""
    best, best_len = None, -1
    for i, entries in enumerate(layers):
        for entry in entries:
            covers = name == entry or ("." in entry and name.startswith(entry + "."))
            if covers and len(entry) > best_len:
                best, best_len = i, len(entry)
    return best


def upward_imports(graph: dict, layers=REFERENCE_LAYERS) -> list:
    """(importer, its layer, imported, its layer) for every import of a higher layer."""
    return sorted((a, layer_of(a, layers), b, layer_of(b, layers)) for a, deps in graph.items() for b in deps
                  if layer_of(b, layers) > layer_of(a, layers))


def cycles(graph: dict) -> list:
    """The strongly connected components of more than one node (each an import cycle), sorted."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v):  # Tarjan
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(out)


def package_graphs(graph: dict) -> dict:
    """{package: graph between its direct children}: a module below the package stands for the child
    (submodule or subpackage) that contains it; the package's own ``__init__`` is left out."""
    packages = {a for name in graph for a in _ancestors(name)}
    out = {}
    for pkg in sorted(packages):
        def child(name, pkg=pkg):
            rest = name[len(pkg) + 1:] if name.startswith(pkg + ".") else None
            return None if rest is None else f"{pkg}.{rest.split('.')[0]}"
        edges = {}
        for a, deps in graph.items():
            ca = child(a)
            if ca is None:
                continue
            edges.setdefault(ca, set())
            edges[ca].update(cb for cb in map(child, deps) if cb is not None and cb != ca)
        out[pkg] = edges
    return out


def test_every_reference_module_has_a_layer():
    assert [m for m in module_files(ROOT) if layer_of(m) is None] == []


def _reference_graph() -> dict:
    """The import graph of reference."""
    return import_graph()


def test_no_reference_module_imports_from_a_higher_layer():
    assert upward_imports(_reference_graph()) == []


def test_no_import_cycle_between_reference_modules():
    assert cycles(_reference_graph()) == []


def test_no_import_cycle_between_reference_packages():
    found = {pkg: cycles(g) for pkg, g in package_graphs(_reference_graph()).items()}
    assert {pkg: c for pkg, c in found.items() if c} == {}


def test_the_import_checks_see_lazy_relative_and_absolute_imports(tmp_path):
    """The checkers on a made-up package: a function-level relative import, an absolute one, a package
    run by importing its submodule, an upward import and two cycles are all found."""
    files = {
        "pkg/__init__.py": "",
        "pkg/low.py": "def f():\n    from .high import g\n",
        "pkg/high.py": "import pkg.sub.leaf\n",
        "pkg/sub/__init__.py": "from .. import low\n",
        "pkg/sub/leaf.py": "from ..low import f\n",
    }
    for rel, text in files.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    modules = module_files(tmp_path, "pkg")
    assert import_statements("pkg.low", modules["pkg.low"], modules) == [("pkg.high", ("g",), "f")]
    assert import_graph(tmp_path, "pkg", {("pkg.low", "f", "pkg.high", ("g",))})["pkg.low"] == set()
    graph = import_graph(tmp_path, "pkg")
    assert graph == {"pkg": set(), "pkg.low": {"pkg.high"}, "pkg.high": {"pkg.sub", "pkg.sub.leaf"},
                     "pkg.sub": {"pkg.low"}, "pkg.sub.leaf": {"pkg.low"}}
    layers = (("pkg.low",), ("pkg.sub",), ("pkg", "pkg.high"))
    assert upward_imports(graph, layers) == [("pkg.low", 0, "pkg.high", 2)]
    assert cycles(graph) == [["pkg.high", "pkg.low", "pkg.sub", "pkg.sub.leaf"]]
    assert package_graphs(graph)["pkg"] == {"pkg.low": {"pkg.high"}, "pkg.high": {"pkg.sub"},
                                            "pkg.sub": {"pkg.low"}}
    assert cycles(package_graphs(graph)["pkg"]) == [["pkg.high", "pkg.low", "pkg.sub"]]
