"""lesph's modules import one another without circles: the import graph of src/lesph (every
``import`` and ``from ... import`` of a lesph module, deferred ones inside functions included,
a package's ``__init__`` a node of its own) is a DAG.  ``pytest tests/test_imports.py -s``
prints its depth and the longest chain."""

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"


def modules() -> dict[str, Path]:
    out = {}
    for p in (SRC / "lesph").rglob("*.py"):
        parts = p.relative_to(SRC).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = p
    return out


def graph() -> dict[str, set[str]]:
    """module -> the lesph modules it imports; ``from pkg import sub`` of submodules is an edge
    to each submodule alone (their package is initialised first either way)."""
    mods = modules()
    edges = {m: set() for m in mods}
    for name, p in mods.items():
        pkg = name if p.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = pkg.split(".")[: len(pkg.split(".")) - (node.level - 1)]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                subs = [f"{target}.{a.name}" for a in node.names if f"{target}.{a.name}" in mods]
                found = subs if len(subs) == len(node.names) else [target, *subs]
            elif isinstance(node, ast.Import):
                found = [a.name for a in node.names]
            else:
                continue
            edges[name] |= {t for t in found if t in mods and t != name}
    return edges


def cycle(edges) -> list[str] | None:
    """One import cycle, or None."""
    state, stack = {}, []

    def visit(v):
        state[v] = 1
        stack.append(v)
        for w in sorted(edges[v]):
            if state.get(w) == 1:
                return stack[stack.index(w):] + [w]
            if w not in state:
                c = visit(w)
                if c:
                    return c
        state[v] = 2
        stack.pop()
        return None

    for v in sorted(edges):
        if v not in state:
            c = visit(v)
            if c:
                return c
    return None


def test_the_import_graph_has_no_cycle():
    edges = graph()
    assert len(edges) > 60 and sum(map(len, edges.values())) > 150   # the parse found them
    c = cycle(edges)
    assert c is None, " -> ".join(c)
    depth = {}

    def d(v):
        if v not in depth:
            depth[v] = 1 + max((d(w) for w in edges[v]), default=0)
        return depth[v]
    top = max(edges, key=d)
    chain = [top]
    while edges[chain[-1]]:
        chain.append(max(edges[chain[-1]], key=d))
    print(f"\n{len(edges)} modules, {sum(map(len, edges.values()))} imports, depth {d(top)}: "
          + " -> ".join(chain))


def test_the_cycle_finder_finds_a_cycle():
    assert cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert cycle({"a": {"b"}, "b": set()}) is None
