"""The floor plan of docs/architecture.md, enforced: imports point down the layers, and no cycles.

Every ``import`` and ``from ... import`` in ``src/flexarm`` counts, also the ones inside functions
(an import put in a function to dodge a cycle is still an arrow of the design).
"""

import ast
import itertools
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "flexarm"

#: Bottom to top.  A package may import its own modules and any package of a lower layer; packages
#: on one layer do not import each other.  ``flexarm`` itself (the public API) and ``__main__`` sit
#: on top of everything.
LAYERS = (
    {"errors"},
    {"arm", "linear", "signals"},
    {"beam", "arm_identity"},
    {"equivalent"},
    {"flatness"},
    {"controllers", "plant", "planning"},
    {"sim"},
    {"analysis"},
    {"experiments", "plots"},
    {"identify", "sweep"},
    {"tuning"},
    {"report"},
    {"cli"},
)
TOP = {"flexarm", "__main__"}


def _module_name(path: Path) -> str:
    parts = path.relative_to(SRC.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in SRC.rglob("*.py")}


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The flexarm modules ``name`` imports (a name imported from a package counts as its
    submodule when there is one)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.split(".")[0] == "flexarm")
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "flexarm":
                continue
            subs = {f"{target}.{a.name}" for a in node.names} & known
            out.update(subs or {target})
            if subs and len(subs) < len(node.names):
                out.add(target)
    return out - {name}


def _graph() -> dict[str, set[str]]:
    mods = _modules()
    known = set(mods)
    return {m: _imports(m, p, known) & known for m, p in mods.items()}


def _layer_of(module: str) -> int:
    parts = module.split(".")
    top = parts[1] if len(parts) > 1 else "flexarm"
    if top in TOP:
        return len(LAYERS)
    for i, layer in enumerate(LAYERS):
        if top in layer:
            return i
    raise AssertionError(f"{module}: package {top!r} is on no layer of docs/architecture.md (add it there and here)")


def _top(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "flexarm"


def _violations(graph):
    bad = []
    for mod, targets in sorted(graph.items()):
        for t in sorted(targets):
            lm, lt = _layer_of(mod), _layer_of(t)
            if lt > lm or (lt == lm and _top(mod) != _top(t) and lm < len(LAYERS)):
                bad.append(f"{mod} -> {t}")
    return bad


def _cycles(graph):
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = itertools.count()

    def visit(v):
        index[v] = low[v] = next(counter)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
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
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_every_import_points_down_the_layers():
    bad = _violations(_graph())
    assert not bad, "imports against the floor plan (docs/architecture.md):\n" + "\n".join(bad)


def test_no_import_cycles():
    # a package's __init__ re-exporting its own modules is not a cycle of the design: leave those edges out
    graph = {m: {t for t in ts if not (m == t.rpartition(".")[0] and _modules_is_package(m))}
             for m, ts in _graph().items()}
    cycles = _cycles(graph)
    assert not cycles, "import cycles:\n" + "\n".join(" <-> ".join(c) for c in cycles)


def _modules_is_package(name: str) -> bool:
    return (SRC.parent / Path(*name.split(".")) / "__init__.py").exists()


@pytest.mark.parametrize("edge,expected", [
    ({"flexarm.beam.modes": {"flexarm.sim.loop"}, "flexarm.sim.loop": set()}, ["flexarm.beam.modes -> flexarm.sim.loop"]),
    ({"flexarm.plant.x": {"flexarm.controllers.y"}, "flexarm.controllers.y": set()},
     ["flexarm.plant.x -> flexarm.controllers.y"]),
    ({"flexarm.sim.loop": {"flexarm.beam.modes"}, "flexarm.beam.modes": set()}, []),
])
def test_the_layer_check_catches_an_upward_or_sideways_import(edge, expected):
    assert _violations(edge) == expected


def test_the_cycle_check_catches_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


# ----------------------------------------------------------------------------- parameter lists

#: At most this many parameters per function (``self``/``cls`` not counted, ``*args``/``**kwargs`` counted
#: one each); more go into a frozen option object checked once.
MAX_PARAMETERS = 8

#: The functions allowed more, each with its reason (``module:qualified name``).
PARAMETER_ALLOWLIST = {
    "flexarm.sim._kernel:_make_loop._run_loop": "the numba kernel: nopython code takes arrays and scalars, not objects",
}


def _parameter_counts(source: str):
    """``(qualified name, parameter count)`` of every function in ``source``."""
    out = []

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                a = child.args
                names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs if x.arg not in ("self", "cls")]
                out.append((prefix + child.name, len(names) + (a.vararg is not None) + (a.kwarg is not None)))
                visit(child, prefix + child.name + ".")
            elif isinstance(child, ast.ClassDef):
                visit(child, prefix + child.name + ".")
            else:
                visit(child, prefix)

    visit(ast.parse(source), "")
    return out


def _long_parameter_lists():
    found = {}
    for name, path in sorted(_modules().items()):
        for qual, n in _parameter_counts(path.read_text(encoding="utf-8")):
            if n > MAX_PARAMETERS:
                found[f"{name}:{qual}"] = n
    return found


def test_no_function_has_more_than_eight_parameters_outside_the_allowlist():
    found = _long_parameter_lists()
    bad = [f"{k} ({n} parameters)" for k, n in found.items() if k not in PARAMETER_ALLOWLIST]
    assert not bad, ("functions with more than eight parameters (put them in a frozen option object, or name them "
                     "in PARAMETER_ALLOWLIST with the reason):\n" + "\n".join(bad))
    stale = sorted(set(PARAMETER_ALLOWLIST) - set(found))
    assert not stale, "allowlisted functions that no longer have more than eight parameters: " + ", ".join(stale)
    assert all(reason.strip() for reason in PARAMETER_ALLOWLIST.values())


def test_the_parameter_count_sees_methods_nested_functions_and_star_arguments():
    src = ("def f(a, b, *c, d=1, **e):\n    def g(x): pass\n"
           "class K:\n    def m(self, a, b, c, d, e, f, g, h, i): pass\n    @classmethod\n    def n(cls): pass\n")
    assert _parameter_counts(src) == [("f", 5), ("f.g", 1), ("K.m", 9), ("K.n", 0)]


MAX_MODULE_LINES = 400


def test_no_module_over_400_lines_without_its_reason_at_the_top():
    # a longer module says why in its docstring ("Over 400 lines on purpose: ...")
    long = []
    for name, path in sorted(_modules().items()):
        text = path.read_text(encoding="utf-8")
        if text.count("\n") > MAX_MODULE_LINES:
            doc = ast.get_docstring(ast.parse(text)) or ""
            if "over 400 lines" not in doc.lower():
                long.append(f"{name} ({text.count(chr(10))} lines)")
    assert not long, "modules over 400 lines with no reason at their top:\n" + "\n".join(long)


def test_code_and_docs_state_their_requirements_themselves():
    # no "issue N", no file outside the repository named as a specification
    import re

    root = SRC.parents[1]
    pattern = re.compile(r"\bissue[\s-]*#?\d+|MATH\.md|\.\./shared", re.IGNORECASE)
    files = sorted(SRC.rglob("*.py")) + sorted((root / "docs").rglob("*.md")) + [root / "README.md"]
    hits = [f"{p.relative_to(root)}:{i}: {line.strip()[:80]}"
            for p in files for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
            if pattern.search(line)]
    assert not hits, "requirements named by reference instead of stated:\n" + "\n".join(hits)
