"""Size and install time of the library alone, a student's set and the full pinned set.

Usage::

    python benchmarks/bench_install.py [--cache] [--no-write]     # from the repository root

Three installs, each into a new virtual environment made with the Python running this script:

* base: ``python -m pip install .``, the library alone (its dependencies from pyproject.toml,
  current releases: numpy, scipy, control, picos, cvxopt, matplotlib, numba, tqdm);
* course: ``python -m pip install -e . -e ./course``, what a student needs (the course guide's
  line: the library, Jupyter, the widgets, otter-grader, sympy; current releases);
* full: ``python -m pip install -r environment.txt``, the quick start's first line (every pin:
  the library, the course, Jupyter, the test tools, the book).

For each: the wall time of the pip command, the size the environment grew by on disk, and the
number of distributions it added. Downloads are included: pip's cache is off (``--no-cache-dir``),
as on a machine that never installed them (``--cache`` uses pip's cache instead). The table goes
to the ``bench_install.py`` section of ``benchmarks/RESULTS.md`` (``--no-write``: printed only).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from results import Section, add_write_option

ROOT = Path(__file__).resolve().parent.parent

SETS = {
    "base (`python -m pip install .`)": ["."],
    "course (`python -m pip install -e . -e ./course`)": ["-e", ".", "-e", "./course"],
    "full (`python -m pip install -r environment.txt`)": ["-r", "environment.txt"],
}


def _size(folder: Path) -> int:
    """Bytes of every regular file under ``folder`` (symlinks not followed)."""
    total = 0
    for dirpath, _, files in os.walk(folder):
        for name in files:
            p = os.path.join(dirpath, name)
            if not os.path.islink(p):
                total += os.stat(p).st_size
    return total


def _distributions(python: Path) -> list[str]:
    out = subprocess.run([str(python), "-m", "pip", "list", "--format=json"], capture_output=True,
                         text=True, check=True).stdout
    return sorted(d["name"].lower() for d in json.loads(out))


def measure(args: list[str], cache: bool) -> tuple[float, int, int, str]:
    """(wall seconds, bytes added, distributions added, pip version) of one install."""
    with tempfile.TemporaryDirectory(prefix="ptsmc-install-") as tmp:
        venv = Path(tmp) / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        python = venv / "bin" / "python"
        size0, dists0 = _size(venv), _distributions(python)
        pip = subprocess.run([str(python), "-m", "pip", "--version"], capture_output=True,
                             text=True, check=True).stdout.split()[1]
        cmd = [str(python), "-m", "pip", "install", "--quiet", *([] if cache else ["--no-cache-dir"]),
               *args]
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=ROOT, check=True)
        wall = time.perf_counter() - t0
        return wall, _size(venv) - size0, len(_distributions(python)) - len(dists0), pip


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", action="store_true", help="use pip's cache (default: off)")
    add_write_option(ap)
    args = ap.parse_args(argv)
    sec = Section("bench_install.py",
                  "install size and time: the library alone, a student's set, the full set",
                  argv if argv is not None else sys.argv[1:])
    body, pips = [], set()
    for label, pip_args in SETS.items():
        wall, size, n, pip = measure(pip_args, args.cache)
        pips.add(pip)
        print(f"{label}: {wall:.0f} s, {size / 1e6:.0f} MB, {n} distributions")
        body.append([label, f"{wall:.0f}", f"{size / 1e6:,.0f}", str(n)])
    sec.text(f"Each set installed into a new virtual environment (pip {', '.join(sorted(pips))}), "
             f"{'with' if args.cache else 'without'} pip's cache"
             f"{'' if args.cache else ' (downloads included)'}; size: what the environment grew by "
             f"on disk.")
    sec.table(["set", "install time [s]", "size [MB]", "distributions installed"], body)
    sec.write(args.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
