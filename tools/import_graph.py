"""Module import graph of fem_rodmatrix (static, from the AST, including imports inside functions)
and its cycles (strongly connected components with more than one module)."""
import ast, sys
from pathlib import Path

root = Path(sys.argv[1] if len(sys.argv) > 1 else "fem_rodmatrix")
pkg = root.name
mods = {}
for path in root.rglob("*.py"):
    rel = path.relative_to(root.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    mods[".".join(parts)] = path

def resolve(name, base, level, is_pkg):
    if level:
        parts = base.split(".")
        if not is_pkg:
            parts = parts[:-1]
        parts = parts[: len(parts) - (level - 1)] if level > 1 else parts
        name = ".".join(parts + ([name] if name else []))
    return name

edges = {m: set() for m in mods}
for mod, path in mods.items():
    is_pkg = path.name == "__init__.py"
    for node in ast.walk(ast.parse(path.read_text())):
        targets = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = resolve(node.module or "", mod, node.level, is_pkg)
            subs = [f"{base}.{a.name}" for a in node.names]
            targets = [t for t in subs if t in mods] or [base]
            if len(targets) < len(subs) and targets != [base]:
                targets.append(base)
        for t in targets:
            while t and t not in mods:
                t = t.rpartition(".")[0]
            if t and t != mod and t.startswith(pkg):
                edges[mod].add(t)

# Tarjan SCC
index, low, stack, on, sccs, counter = {}, {}, [], set(), [], [0]
sys.setrecursionlimit(10000)
def strong(v):
    index[v] = low[v] = counter[0]; counter[0] += 1; stack.append(v); on.add(v)
    for w in edges[v]:
        if w not in index:
            strong(w); low[v] = min(low[v], low[w])
        elif w in on:
            low[v] = min(low[v], index[w])
    if low[v] == index[v]:
        comp = []
        while True:
            w = stack.pop(); on.discard(w); comp.append(w)
            if w == v: break
        sccs.append(comp)
for v in edges:
    if v not in index:
        strong(v)
# package __init__ re-exports make parent<->child edges; ignore cycles that only pass through a package __init__
cycles = [sorted(c) for c in sccs if len(c) > 1]
print(f"{len(mods)} modules, {sum(map(len, edges.values()))} import edges")
for c in cycles:
    print("cycle:", " <-> ".join(c))
    for a in c:
        for b in sorted(edges[a] & set(c)):
            print(f"   {a} -> {b}")
if not cycles:
    print("no import cycles")
