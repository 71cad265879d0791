"""The package's import structure: the folder tree is the layer diagram. Every import,
those inside functions included, follows the layers; no circle; Exudyn only on the Exudyn
side; kernels free of it.

Layers by package, lowest first (a module imports only modules of its own package or of a
lower layer):

0. the base modules directly in the package: version, errors, the settings declarations,
   versions and source hashes; ``processes`` (a package: at most 8 modules lie directly in
   ``orni_exudyn/``), the process pools whose workers end with their parent;
1. kernels: ``fem`` (wing designs, FE, reduction, elastic axis) and ``dynamics`` (flapping
   kinematics, rotations, cycle analysis, the shooting kernel);
2. ``aero``: the aerodynamic kernels (MST strips, tail, the per-step coupling kernel);
3. ``vehicle`` (the vehicle's parameters, its file, the resolved configuration) and ``io``
   (results as plain data, their files and the figures: data in, files out);
4. ``multibody``: the Exudyn side (bridge, wing models, flight model, coupling shell,
   recording, tunnel, orbit, disturbance, trim budget);
5. ``trimming``: the time-marching and the shooting trim;
6. ``parametric``: the frequency sweep and the study runner;
7. ``api`` (the public Python functions, with the CLI's defaults) and ``settings_doc``;
8. ``cli``, a thin command line over ``api``.
The package ``__init__`` (the public facade) is not a layer.
"""
from __future__ import annotations

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "orni_exudyn"

LAYERS = {
    0: ["_version", "errors", "settings", "versions", "processes"],
    1: ["fem", "dynamics"],
    2: ["aero"],
    3: ["vehicle", "io"],
    4: ["multibody"],
    5: ["trimming"],
    6: ["parametric"],
    7: ["api", "settings_doc"],
    8: ["cli"],
}
EXUDYN_SIDE = {"multibody"}
#: at most this many modules directly in orni_exudyn/ (``__init__`` and ``_version`` count)
MAX_TOP_MODULES = 8
# optional dependencies whose import may stay inside a function
OPTIONAL = {"numba", "matplotlib", "mpl_toolkits", "PIL", "dask", "distributed"}


def _modules() -> dict[str, Path]:
    out = {}
    for p in PKG.rglob("*.py"):
        if "__pycache__" in p.parts:
            continue
        parts = p.relative_to(PKG).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


def _layer(mod: str) -> int | None:
    top = mod.split(".")[0]
    for k, names in LAYERS.items():
        if top in names:
            return k
    return None


def _imports(mod: str, path: Path, mods: dict):
    """(target module inside the package or None, external top-level name, line) of every
    import statement, anywhere in the file."""
    is_pkg = path.name == "__init__.py"
    base = mod.split(".") if is_pkg else mod.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for a in node.names:
                name = a.name
                if name.startswith("orni_exudyn"):
                    yield name[len("orni_exudyn."):] or "", None, node.lineno
                else:
                    yield None, name.split(".")[0], node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                if (node.module or "").startswith("orni_exudyn"):
                    tgt = node.module[len("orni_exudyn."):]
                else:
                    yield None, (node.module or "").split(".")[0], node.lineno
                    continue
            else:
                b = base[:len(base) - (node.level - 1)] if node.level > 1 else base
                tgt = ".".join(b + ([node.module] if node.module else []))
            for a in node.names:
                cand = f"{tgt}.{a.name}" if tgt else a.name
                yield (cand if cand in mods else tgt), None, node.lineno


def _graph():
    mods = _modules()
    edges, external = {}, {}
    for m, p in mods.items():
        es, ex = set(), []
        for tgt, ext, line in _imports(m, p, mods):
            if tgt is not None and tgt in mods and tgt != m:
                es.add(tgt)
            elif ext:
                ex.append((ext, line))
        edges[m], external[m] = es, ex
    return mods, edges, external


def test_every_module_has_a_layer():
    mods, _, _ = _graph()
    missing = [m for m in mods if m and _layer(m) is None]
    assert not missing, f"modules without a layer in LAYERS: {missing}"


def test_no_import_circle():
    mods, edges, _ = _graph()
    edges = {m: {t for t in es if t} for m, es in edges.items() if m}
    state, stack, cycles = {}, [], []

    def visit(v):
        state[v] = 1
        stack.append(v)
        for w in sorted(edges[v]):
            if state.get(w) == 1:
                cycles.append(stack[stack.index(w):] + [w])
            elif w not in state:
                visit(w)
        stack.pop()
        state[v] = 2

    for v in sorted(edges):
        if v not in state:
            visit(v)
    assert not cycles, "import circles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_imports_follow_the_layers():
    mods, edges, _ = _graph()
    bad = []
    for m, es in edges.items():
        if not m:
            continue
        for t in es:
            if t and _layer(t) > _layer(m):
                bad.append(f"{m} (layer {_layer(m)}) imports {t} (layer {_layer(t)})")
    assert not bad, "\n".join(sorted(bad))


def test_exudyn_only_on_the_exudyn_side():
    mods, _, external = _graph()
    bad = [f"{m}:{line}" for m, ex in external.items() for name, line in ex
           if name == "exudyn" and m.split(".")[0] not in EXUDYN_SIDE]
    assert not bad, f"Exudyn imported outside the Exudyn side: {bad}"


#: package imports that stay inside functions, and why (every other import is at the top)
LAZY = {
    "cli": "the command line imports what a command needs (no Exudyn for `modes`, `designs`)",
    "api": "`import orni_exudyn` stays light: a function imports its layer when it is called",
    "": "the package facade loads the Exudyn bridge on first use (__getattr__)",
    "multibody.wingmodel": "Exudyn is optional for the FE model and the reduction (the bridge)",
    "multibody.coupling": "numba is optional (the compiled kernel)",
    "aero": "numba is optional (aero.numba_available, coupling_kernel_function)",
}


def test_imports_stay_inside_functions_only_for_a_declared_reason():
    """Function-level imports were how the old circles were held together: with the layers
    acyclic, a package module imports at its top, except where LAZY says why."""
    bad = []
    for m, p in _modules().items():
        for fn in ast.walk(ast.parse(p.read_text())):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                internal = isinstance(node, ast.ImportFrom) and (
                    node.level > 0 or (node.module or "").startswith("orni_exudyn"))
                if internal and m not in LAZY and m.split(".")[0] not in LAZY:
                    bad.append(f"{m}:{node.lineno} imports {node.module} inside {fn.name}")
    assert not bad, "\n".join(bad)


def test_only_optional_dependencies_are_imported_inside_functions():
    """Package-internal imports may stay inside functions (they are checked above);
    external ones only for optional dependencies, or the standard library and core numerical
    stack when they are cheap to defer."""
    core = {"numpy", "scipy", "exudyn"}
    bad = []
    for m, p in _modules().items():
        tree = ast.parse(p.read_text())
        for fn in ast.walk(tree):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                if isinstance(node, (ast.Import, ast.ImportFrom)) and not getattr(node, "level", 0):
                    names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                             else [node.module or ""])
                    for n in names:
                        top = n.split(".")[0]
                        if top in OPTIONAL or top == "orni_exudyn":
                            continue
                        if top in core and m.split(".")[0] in EXUDYN_SIDE | {"fem", "aero"}:
                            continue
                        import sys

                        if top in sys.stdlib_module_names or top in core:
                            continue
                        bad.append(f"{m}:{node.lineno} imports {n} inside a function")
    assert not bad, "\n".join(bad)


def test_the_folder_tree_is_the_layer_diagram():
    """At most MAX_TOP_MODULES modules lie directly in the package, every subpackage is a
    layer of its own, and setup.cfg installs each of them (a fresh install is the check)."""
    top = sorted(p.stem for p in PKG.glob("*.py"))
    assert len(top) <= MAX_TOP_MODULES, f"{len(top)} modules directly in orni_exudyn/: {top}"
    subs = sorted(p.parent.name for p in PKG.glob("*/__init__.py"))
    layered = {n for names in LAYERS.values() for n in names}
    assert set(subs) <= layered, f"subpackages without a layer: {set(subs) - layered}"
    cfg = (PKG.parent / "setup.cfg").read_text()
    missing = [s for s in subs if f"orni_exudyn.{s}\n" not in cfg]
    assert not missing, f"subpackages not listed in setup.cfg [options] packages: {missing}"


#: the longest function or class in the package, in lines (a unit along its own steps)
MAX_UNIT_LINES = 150


def test_no_function_or_class_is_longer_than_its_steps():
    long = []
    for m, p in _modules().items():
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_UNIT_LINES:
                    long.append(f"{m}.{node.name}: {n} lines")
    assert not long, f"units over {MAX_UNIT_LINES} lines: {long}"


def test_no_module_imports_another_modules_private_names():
    """A leading underscore means "this module's own": no package module, test, study or
    benchmark imports one from another module (the dunder names and the package's
    ``_version`` module aside)."""
    root = PKG.parent
    bad = []
    for folder in ("orni_exudyn", "tests", "studies", "benchmarks"):
        for p in (root / folder).rglob("*.py"):
            for node in ast.walk(ast.parse(p.read_text())):
                if not isinstance(node, ast.ImportFrom) or node.level or not (
                        node.module or "").startswith("orni_exudyn"):
                    continue
                for a in node.names:
                    if a.name.startswith("_") and not a.name.startswith("__"):
                        bad.append(f"{p.relative_to(root)}:{node.lineno} imports {a.name} "
                                   f"from {node.module}")
    assert not bad, "\n".join(bad)
