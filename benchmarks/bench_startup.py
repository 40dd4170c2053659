"""A worker's first run: what a fresh process pays beyond its second run (imports, numba's
cache loads), simulating one stretch run and extracting its features; with ``--before``, the
same for another commit's code, in turns (issue 30: at most 2 s more than before the kernels)."""

from __future__ import annotations

from pathlib import Path

from trees import run_under, short_commit

from fdd.paths import REPO_ROOT

PROFILE, SECONDS = "stretch", 30.0
ROUNDS = 3  # fresh processes per tree; the fastest of each figure counts


def _fresh(tree: Path) -> list[float]:
    return [float(v) for v in run_under(tree, "time_startup.py", PROFILE, str(SECONDS)).split()]


def run(machine: str, before: Path | None = None) -> str:
    trees = {REPO_ROOT: "this commit"} | ({before: "before"} if before else {})
    for tree in trees:  # a new tree's kernels compile into its cache once, untimed
        _fresh(tree)
    best = {tree: [float("inf")] * 4 for tree in trees}
    for _ in range(ROUNDS):
        for tree in trees:
            best[tree] = [min(a, b) for a, b in zip(best[tree], _fresh(tree), strict=True)]
    rows = []
    for tree, (sim1, sim2, feat1, feat2) in best.items():
        extra = sim1 - sim2 + feat1 - feat2
        rows.append(f"| {short_commit(tree)} ({trees[tree]}) | {sim1:.2f} s | {sim2:.2f} s | "
                    f"{feat1:.2f} s | {feat2:.2f} s | **{extra:.2f} s** |")  # fmt: skip
    table = "\n".join(rows)
    return f"""## A worker's first run (`python benchmarks/run.py startup [--before COMMIT]`)

A fresh process (as a batch worker starts) simulates one {SECONDS:g} s Normal run under the
`{PROFILE}` profile twice, then extracts its features twice; the first of each includes the
imports and the loading of compiled kernels from their cache (compiled before, untimed), the
second does not. Fastest of {ROUNDS} processes per commit, taken in turns; {machine}. Target
(issue 30): the first run's cost at most 2 s more than before the compiled kernels.

| code | simulate, first | simulate, second | features, first | features, second | first-run cost |
|---|---|---|---|---|---|
{table}
"""
