"""`make bench`: run the benchmarks and rewrite their sections of docs/benchmarks.md.

Usage: python benchmarks/run.py [NAME ...] [--before COMMIT]   (default: every benchmark)

Each benchmark returns Markdown; its section in docs/benchmarks.md sits between
``<!-- bench:NAME -->`` markers, so running one benchmark leaves the others' results intact.
With ``--before COMMIT``, the benchmarks that can (``features``, ``startup``) time that
commit's code too, checked out in a temporary git worktree, in turns with this one's on the
same inputs: before and after side by side, in one run on one machine.
"""

from __future__ import annotations

import contextlib
import importlib
import inspect
import os
import platform
import re
import subprocess
import sys
import tempfile
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core per process, as batch workers run

sys.path.insert(0, str(Path(__file__).parent))

from fdd.atomic import atomic_path

# Modules, imported only when run: spawned worker processes re-import this file, and must not
# pay for (or count in their memory) the libraries of the other benchmarks.
BENCHMARKS = {
    "sim": "bench_sim",
    "amcl": "bench_amcl",
    "campaign": "bench_campaign",
    "features": "bench_features",
    "scan_match": "bench_scan_match",
    "train": "bench_train",
    "ros": "bench_ros",
    "scale": "bench_scale",
    "scale10": "bench_scale10",
    "startup": "bench_startup",
}
DOC = Path(__file__).resolve().parents[1] / "docs" / "benchmarks.md"
HEADER = """# Benchmarks

Written by `make bench` (`python benchmarks/run.py [NAME ...]`); every figure below is the
output of that command on the machine named in its section. Targets are DESIGN section 7.
"""


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    from fdd.provenance import provenance

    commit = provenance()["git_commit"]
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, commit {commit}"


def update(doc: str, name: str, body: str) -> str:
    block = f"<!-- bench:{name} -->\n{body.strip()}\n<!-- /bench:{name} -->"
    pattern = re.compile(rf"<!-- bench:{name} -->.*?<!-- /bench:{name} -->", re.S)
    if pattern.search(doc):
        return pattern.sub(lambda _: block, doc)
    return doc.rstrip() + "\n\n" + block + "\n"


@contextlib.contextmanager
def worktree(commit: str | None):
    """A detached checkout of ``commit`` in a temporary folder (None without one), removed
    after; its numba kernels compile into their own cache on first use."""
    if commit is None:
        yield None
        return
    root = Path(__file__).resolve().parents[1]
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "before"
        git = ["git", "-C", str(root), "worktree"]
        try:
            subprocess.run([*git, "add", "--detach", str(tree), commit], check=True)
        except subprocess.CalledProcessError:
            sys.exit(f"--before {commit}: not a commit git can check out here")
        try:
            yield tree
        finally:
            subprocess.run([*git, "remove", "--force", str(tree)], check=True)


def main(args: list[str]) -> None:
    before = None
    if "--before" in args:
        at = args.index("--before")
        if at + 1 == len(args):
            sys.exit("--before needs a commit (a hash, tag or branch)")
        before = args[at + 1]
        args = args[:at] + args[at + 2 :]
    names = args
    unknown = sorted(set(names) - set(BENCHMARKS))
    if unknown:
        sys.exit(f"unknown benchmark(s) {unknown}; known: {sorted(BENCHMARKS)}")
    doc = DOC.read_text() if DOC.exists() else HEADER
    with worktree(before) as tree:
        for name in names or list(BENCHMARKS):
            print(f"running benchmark {name} ...", file=sys.stderr)
            bench = importlib.import_module(BENCHMARKS[name]).run
            compares = "before" in inspect.signature(bench).parameters
            body = bench(machine(), before=tree) if compares and tree else bench(machine())
            print(body)
            doc = update(doc, name, body)
    with atomic_path(DOC) as tmp:
        tmp.write_text(doc)
    print(f"wrote {DOC}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
