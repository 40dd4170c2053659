"""`make bench`: run the benchmarks and rewrite their sections of docs/benchmarks.md.

Usage: python benchmarks/run.py [NAME ...]   (default: every benchmark)

Each benchmark returns Markdown; its section in docs/benchmarks.md sits between
``<!-- bench:NAME -->`` markers, so running one benchmark leaves the others' results intact.
"""

from __future__ import annotations

import importlib
import os
import platform
import re
import sys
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


def main(names: list[str]) -> None:
    unknown = sorted(set(names) - set(BENCHMARKS))
    if unknown:
        sys.exit(f"unknown benchmark(s) {unknown}; known: {sorted(BENCHMARKS)}")
    doc = DOC.read_text() if DOC.exists() else HEADER
    for name in names or list(BENCHMARKS):
        print(f"running benchmark {name} ...", file=sys.stderr)
        body = importlib.import_module(BENCHMARKS[name]).run(machine())
        print(body)
        doc = update(doc, name, body)
    with atomic_path(DOC) as tmp:
        tmp.write_text(doc)
    print(f"wrote {DOC}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
