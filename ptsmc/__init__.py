"""ptsmc: reproduce, audit and extend Mary & Kara (2016), P + sliding-mode control of a 2-link arm.

The public API, importable from the package root (``from ptsmc import simulate``). Names are
loaded on first use, so ``import ptsmc`` stays cheap (numba, picos and matplotlib load only when
a name that needs them is used).

Data (the paper's numbers live in data files, never in code)
    :func:`load_dataset`, :class:`Dataset`: Table 2, eq. (67), Remark 3 and section 6's
    scenarios, from the packaged files or a folder of your own.
Model
    :class:`Plant` (eq. 1, 66), :class:`InertiaBounds` (Assumption 1), :class:`Reference`
    (eq. 67).
Control
    :class:`ProposedController` (eq. 8 with the boundary layer of Remark 3),
    :class:`ComputedTorqueController`, :class:`SlidingModeController`,
    :class:`PDSMCController`, :class:`ZeroController`, :func:`make_controller`,
    :data:`COMPARED` (the laws compared in section 6).
Simulation
    :class:`Scenario`, :class:`Row`, :func:`make_rows`, :func:`simulate` (compiled batch RK4),
    :class:`SimulationResult`, :data:`METRIC_NAMES`, :func:`precompile` (the kernel, ahead of
    use, on two cores).
Analysis
    :func:`paper_lmi` (eq. 64-65 as stated), :func:`certify_boundary_layer` and
    :func:`design_boundary_layer` (the corrected LMI), :func:`condition18_grid` (Theorem 1,
    eq. 18), :func:`monte_carlo` (perturbed arms), :func:`design_for` (certified gains for an arm
    and its controller: ``python -m ptsmc design``).
Reproduction
    :func:`paper_batch` (section 6's 16 closed loops), :func:`reproduce` (every artefact).
Errors
    :class:`PtsmcError` and its subclasses :class:`InputError`, :class:`DataError`,
    :class:`InfeasibleError`, :class:`SimulationError` (:mod:`ptsmc.errors`).

Example
-------
>>> import ptsmc
>>> ds = ptsmc.load_dataset()
>>> rows = ptsmc.make_rows([ds.controllers["proposed"]], [ds.scenarios["nominal"]], ds.plant)
>>> result = ptsmc.simulate(rows)                                    # doctest: +SKIP
"""

from __future__ import annotations

import importlib

#: public name -> the module that defines it
_API = {
    "load_dataset": "ptsmc.problem.dataset",
    "Dataset": "ptsmc.problem.dataset",
    "Plant": "ptsmc.problem.plant",
    "InertiaBounds": "ptsmc.problem.plant",
    "Reference": "ptsmc.problem.reference",
    "ProposedController": "ptsmc.problem.controllers",
    "ComputedTorqueController": "ptsmc.problem.controllers",
    "SlidingModeController": "ptsmc.problem.controllers",
    "PDSMCController": "ptsmc.problem.controllers",
    "ZeroController": "ptsmc.problem.controllers",
    "make_controller": "ptsmc.problem.controllers",
    "COMPARED": "ptsmc.problem.controllers",
    "Scenario": "ptsmc.problem.scenario",
    "Row": "ptsmc.simulation.rows",
    "make_rows": "ptsmc.simulation.rows",
    "simulate": "ptsmc.simulation.simulate",
    "precompile": "ptsmc.simulation.simulate",
    "SimulationResult": "ptsmc.simulation.result",
    "METRIC_NAMES": "ptsmc.simulation.metrics",
    "paper_lmi": "ptsmc.analysis.lmi.paper",
    "certify_boundary_layer": "ptsmc.analysis.lmi.design",
    "design_boundary_layer": "ptsmc.analysis.lmi.design",
    "condition18_grid": "ptsmc.analysis.theorem1",
    "monte_carlo": "ptsmc.analysis.robustness.montecarlo",
    "design_for": "ptsmc.audit.design_report",
    "paper_batch": "ptsmc.audit.reproduce",
    "reproduce": "ptsmc.audit.reproduce",
    "PtsmcError": "ptsmc.errors",
    "InputError": "ptsmc.errors",
    "DataError": "ptsmc.errors",
    "InfeasibleError": "ptsmc.errors",
    "SimulationError": "ptsmc.errors",
}

__all__ = sorted(_API)


def __getattr__(name: str):
    """Import a public name of :data:`__all__` on first use (PEP 562)."""
    if name == "__version__":  # one source of truth: pyproject.toml, via the installed metadata
        from importlib.metadata import version

        return version("ptsmc")
    if name in _API:
        value = getattr(importlib.import_module(_API[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'ptsmc' has no attribute {name!r}")


def __dir__() -> list[str]:
    """List the public API with the module's own names."""
    return sorted(set(globals()) | set(__all__))
