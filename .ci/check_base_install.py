"""The library's commands need none of the course's, the notebooks' or the book's tools.

Usage::

    python .ci/check_base_install.py OUT [--not-installed]

Runs ``simulate``, ``lmi``, ``montecarlo`` and ``reproduce --no-figures --out OUT`` in this process
(through :func:`ptsmc.cli.main.main`, as ``python -m ptsmc`` does) and a gain sweep from Python
(:func:`ptsmc.analysis.robustness.sweep.gain_sweep`, no scheduler), then fails if any of Jupyter,
IPython, ipywidgets, nbformat, Sphinx, myst-nb, otter-grader, Dask or sympy was imported. With
``--not-installed`` it also fails if any of them is installed at all: the check for an environment
made by ``pip install`` of the wheel alone, where the library's dependencies must not pull them in.
``OUT/data/results/`` then holds the tables ``reproduce`` wrote, for comparison with another
environment's. Run by ``.ci/run`` (in a fresh environment per Python version) and by
``tests/architecture/test_packaging.py`` (in the pinned environment, where they are installed).
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import sys
from pathlib import Path

#: top-level modules the library must not import: the notebooks' (Jupyter, IPython, widgets,
#: nbformat), the book's (Sphinx, myst-nb), the grader's (otter), the cluster's (Dask) and
#: notebook 01's (sympy)
FORBIDDEN = ("jupyter", "jupyter_core", "jupyter_client", "jupyterlab", "notebook", "IPython",
             "ipykernel", "ipywidgets", "nbformat", "nbconvert", "nbclient", "sphinx", "myst_nb",
             "otter", "dask", "distributed", "sympy")


def main(argv: list[str]) -> int:
    """Run the commands into ``argv[0]``, then check the modules loaded; return the exit status."""
    if not argv or argv[0].startswith("-"):
        print(__doc__, file=sys.stderr)
        return 2
    out = Path(argv[0])
    out.mkdir(parents=True, exist_ok=True)
    from ptsmc.cli.main import main as ptsmc

    commands = [
        ["simulate", "--controller", "proposed", "--scenario", "noise", "--duration", "0.2",
         "--csv", str(out / "simulate.csv")],
        ["lmi"],
        ["montecarlo", "--samples", "4", "--seed", "1", "--quiet",
         "--csv", str(out / "montecarlo.csv")],
        ["reproduce", "--no-figures", "--quiet", "--out", str(out)],
    ]
    for cmd in commands:
        with contextlib.redirect_stdout(io.StringIO()):
            status = ptsmc(cmd)
        if status != 0:
            print(f"python -m ptsmc {' '.join(cmd)}: exit status {status}", file=sys.stderr)
            return 1
    from ptsmc.analysis.robustness.sweep import gain_sweep
    from ptsmc.problem.dataset import load_dataset

    gain_sweep([5.0], [55.0], data=load_dataset(), duration=0.05)   # Dask only with a scheduler
    loaded = sorted({m.split(".")[0] for m in sys.modules} & set(FORBIDDEN))
    if loaded:
        print(f"the library's commands imported {', '.join(loaded)}", file=sys.stderr)
        return 1
    if "--not-installed" in argv[1:]:
        present = [m for m in FORBIDDEN if importlib.util.find_spec(m) is not None]
        if present:
            print(f"installed with the library alone: {', '.join(present)}", file=sys.stderr)
            return 1
    print(f"simulate, lmi, montecarlo, reproduce --no-figures, gain_sweep: ran, importing none of "
          f"{len(FORBIDDEN)} course/notebook/book/cluster modules")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
