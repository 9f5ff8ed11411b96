"""Summarise the tolerance audit: for every comparison site (test file:line) the largest
difference/tolerance ratio seen under each BLAS variant, flagged when its margin is under 10x.

    .venv/bin/python tools/audit_report.py default SandyBridge Haswell refblas

reads ``audit/tolaudit_<variant>.jsonl`` as written by ``make test-blas``. A ratio that changes
between variants (by > 0.01) is round-off; one that does not is a discretisation or truncation
error, the same on every machine."""

from __future__ import annotations

import collections
import json
import sys
from pathlib import Path


def load(variant: str, directory: Path) -> dict:
    worst = collections.defaultdict(float)
    path = directory / f"tolaudit_{variant}.jsonl"
    if path.exists():
        for line in path.read_text().splitlines():
            row = json.loads(line)
            worst[row["where"]] = max(worst[row["where"]], row["ratio"])
    return worst


def main(variants, directory=Path("audit"), show_above: float = 0.05) -> int:
    data = {v: load(v, directory) for v in variants}
    sites = sorted(set().union(*data.values()))
    print(f"{len(sites)} comparison sites; ratio = |difference| / tolerance (1 = at the edge)")
    fragile = 0
    for site in sorted(sites, key=lambda s: -max(d.get(s, 0.0) for d in data.values())):
        ratios = [data[v].get(site, float("nan")) for v in variants]
        worst = max(r for r in ratios if r == r)
        if worst <= show_above:
            continue
        spread = max(ratios) - min(ratios)
        # the BLAS moves the difference by more than 1 % of the tolerance: round-off dominated
        kind = "round-off" if spread > 0.01 else "deterministic"
        flag = "  <-- margin < 10x" if worst > 0.1 and kind == "round-off" else ""
        fragile += bool(flag)
        print(f"{site:34s} {kind:13s} " + " ".join(f"{v}={r:.3g}" for v, r in zip(variants, ratios)) + flag)
    print(f"{fragile} round-off comparisons with less than 10x margin")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:] or ["default"]))
