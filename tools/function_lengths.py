"""Functions longer than a limit (default 60 lines, docstring included), longest first.

    python3 tools/function_lengths.py [--limit 60] fem_rodmatrix benchmarks tests
"""

from __future__ import annotations

import argparse
import ast
from pathlib import Path


def long_functions(paths, limit: int):
    found = []
    for root in paths:
        for path in sorted(Path(root).rglob("*.py")):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    length = node.end_lineno - node.lineno + 1
                    if length > limit:
                        found.append((length, f"{path}:{node.lineno}", node.name))
    return sorted(found, reverse=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=int, default=60)
    parser.add_argument("paths", nargs="*", default=["fem_rodmatrix", "benchmarks"])
    args = parser.parse_args()
    rows = long_functions(args.paths, args.limit)
    for length, where, name in rows:
        print(f"{length:5d}  {name:40s} {where}")
    print(f"{len(rows)} functions over {args.limit} lines")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
