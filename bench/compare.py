"""`make bench-compare`: every number of bench/results/*.json against the last committed version of
the file (git HEAD, or --against REV), as new / committed ratios.

    python bench/compare.py [--against HEAD] [--all]

Only timing-like leaves are listed by default (a last key ending in _ms, _us or _s, a real-time
factor, a ratio: "over" in the key or under "ratios"; --all lists every number). For times a ratio
below 1 is faster; for real-time factors above 1 is. Each file's load average is printed beside it:
ratios across runs at different loads mislead.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

from results_io import RESULTS

TIMING_SUFFIXES = ("_ms", "_us", "_s", "ms_per_tick")


def timing_like(path: str) -> bool:
    leaf = path.rsplit(".", 1)[-1].split("[", 1)[0]
    return (leaf.endswith(TIMING_SUFFIXES) or "real_time_factor" in leaf or "over" in leaf
            or path.startswith("ratios."))
SKIP_KEYS = ("when", "machine", "cpus", "load_average")


def leaves(value, path: str = "") -> Iterator[tuple[str, float]]:
    """(dotted path, number) of every numeric leaf of a JSON value."""
    if isinstance(value, dict):
        for key, item in value.items():
            if not path and key in SKIP_KEYS:
                continue
            yield from leaves(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            yield from leaves(item, f"{path}[{index}]")
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        yield path, float(value)


def committed(path: Path, revision: str) -> dict | None:
    root = Path(subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=path.parent, capture_output=True,
                               text=True, check=True).stdout.strip())
    shown = subprocess.run(["git", "show", f"{revision}:{path.resolve().relative_to(root).as_posix()}"], cwd=root,
                           capture_output=True, text=True)
    return json.loads(shown.stdout) if shown.returncode == 0 else None


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", default="HEAD", help="git revision of the baseline results")
    parser.add_argument("--all", action="store_true", help="every number, not only the timing-like ones")
    args = parser.parse_args()
    files = sorted(p for p in RESULTS.glob("*.json") if not p.name.startswith("profile_"))  # not timings
    if not files:
        print(f"no results in {RESULTS}: run make bench first", file=sys.stderr)
        return 1
    for path in files:
        new, old = json.loads(path.read_text()), committed(path, args.against)
        if old is None:
            print(f"\n## {path.name}: not committed at {args.against}, nothing to compare")
            continue
        load_new, load_old = new.get("load_average", [float("nan")])[0], old.get("load_average", [float("nan")])[0]
        print(f"\n## {path.name}  (new {new.get('when', '?')}, load {load_new:.2f}; committed {old.get('when', '?')}, "
              f"load {load_old:.2f})")
        baseline = dict(leaves(old))
        for key, value in leaves(new):
            if key not in baseline or not (args.all or timing_like(key)):
                continue
            before = baseline[key]
            ratio = f"{value / before:8.3f}" if before else "       -"
            print(f"{ratio}  {key}: {before:.4g} -> {value:.4g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
