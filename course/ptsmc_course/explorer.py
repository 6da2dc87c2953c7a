"""Live gain explorer of the proposed law (notebook 06): sliders re-simulate the four controllers.

Two layers, so the part that computes can be tested without a browser:

- :func:`explorer_update` (pure): gains, scenario and link in; the paper-layout figure (position,
  error, torque of that link, :func:`ptsmc.plots.tracking_figure`) of the four compared
  controllers and the proposed law's metrics out. It re-simulates through
  :func:`ptsmc.montecarlo.compare_controllers` (4 rows x 5 s, a few milliseconds) and builds the
  figure (tens of milliseconds; drawing the PNG in a notebook takes about as long again).
- :func:`gain_explorer`: the ``ipywidgets.interactive`` wrapper (sliders for kp, h, c, phi, a
  scenario dropdown, a link dropdown) calling it. ``ipywidgets`` is imported only there, so the
  package does not need it.

Each slider sets both joints to the same value (the Remark 3 gains are equal per joint).
"""

from __future__ import annotations

from matplotlib.figure import Figure

from ptsmc.analysis.robustness.sweep import compare_controllers
from ptsmc.errors import InputError, InputTypeError
from ptsmc.figures.paper import tracking_figure
from ptsmc.problem.controllers import COMPARED, ProposedController
from ptsmc.problem.dataset import Dataset, check_dataset
from ptsmc.simulation.metrics import METRIC_NAMES, METRIC_UNIT
from ptsmc.simulation.steps import DEFAULT_DT

__all__ = ["explorer_update", "gain_explorer", "default_gains", "SLIDER_RANGES"]

#: slider (min, max, step) of kp [N m/rad], h [N m], c [1/s]; for phi [rad/s] the log10 range
#: (min, max, step) of an ``ipywidgets.FloatLogSlider``
SLIDER_RANGES = {"kp": (0.0, 50.0, 0.5), "h": (0.0, 200.0, 1.0), "c": (0.5, 20.0, 0.5),
                 "phi": (-2.5, 0.0, 0.05)}


def default_gains(data: Dataset) -> dict[str, float]:
    """Return the proposed law's gains of a dataset (Remark 3), joint 1: kp, h, c, phi.

    Parameters
    ----------
    data : Dataset
        From :func:`ptsmc.problem.dataset.load_dataset`.

    Returns
    -------
    dict of str to float
    """
    p = check_dataset(data).controller("proposed")
    return {"kp": p.kp[0], "h": p.h[0], "c": p.c[0], "phi": p.phi}


def explorer_update(kp: float, h: float, c: float, phi: float, scenario: str = "disturbance",
                    link: int = 1, *, data: Dataset) -> tuple[Figure, dict[str, float]]:
    """Re-simulate the four compared controllers with these proposed-law gains; figure + metrics.

    Parameters
    ----------
    kp : float
        Proportional gain [N m/rad], >= 0 (both joints).
    h : float
        Switching gain [N m], >= 0 (both joints).
    c : float
        Sliding slope [1/s], > 0 (both joints).
    phi : float
        Boundary-layer width [rad/s], > 0.
    scenario : str
        A scenario of ``data`` (``nominal``, ``uncertainty``, ``noise``, ``disturbance``).
    link : {1, 2}
        The joint shown and measured.
    data : Dataset
        The plant, the other controllers' gains and the scenarios.

    Returns
    -------
    fig : Figure
        Position (a), error (b), torque (c) of ``link`` for the four controllers (the paper's
        layout, fixed controller colours), titled with the gains.
    metrics : dict of str to float
        The proposed law's metrics on ``link``: every name of ``METRIC_NAMES`` (units
        ``METRIC_UNITS``; e.g. ``rms`` [rad] after the transient, ``chattering`` [N m/s]).

    Raises
    ------
    InputError
        A gain out of range or not a number, an unknown scenario, ``link`` not 1 or 2. Gains
        stiffer than the 1 ms step allows (large h / phi) run with a finer step
        (:func:`ptsmc.montecarlo.auto_step`), named in the figure title.
    """
    _check_link(link)
    sc = check_dataset(data).scenario(scenario)
    ctrl = ProposedController(kp=kp, h=h, c=c, phi=phi)
    gains = {"kp": ctrl.kp, "h": ctrl.h, "c": ctrl.c, "phi": ctrl.phi}
    res = compare_controllers(sc, data=data, proposed=gains, controllers=COMPARED)  # finer dt if stiff
    j = int(link) - 1
    i = res.index("proposed", sc.name)
    metrics = {m: float(res.metrics[i, k, j]) for k, m in enumerate(METRIC_NAMES)}
    title = (rf"proposed law $k_p$ = {ctrl.kp[0]:g}, $h$ = {ctrl.h[0]:g}, $c$ = {ctrl.c[0]:g}, "
             rf"$\phi$ = {ctrl.phi:.3g}: scenario '{sc.name}', link {link}"
             + ("" if res.dt == DEFAULT_DT else f" (RK4 dt = {res.dt * 1e3:.3g} ms: stiff layer)"))
    fig = tracking_figure(res, sc.name, int(link), controllers=COMPARED, title=title)
    return fig, metrics


def gain_explorer(data: Dataset, scenario: str = "disturbance", link: int = 1):
    """Sliders for the proposed law's gains, redrawing :func:`explorer_update` on release.

    Defaults are the gains of ``data`` (:func:`default_gains`); ranges
    :data:`SLIDER_RANGES` (phi on a log slider). Below the figure it prints the proposed law's
    RMS error and chattering index on the chosen link; gains it cannot simulate (more than the
    step budget) print the reason instead of a figure.

    Parameters
    ----------
    data : Dataset
        From :func:`ptsmc.problem.dataset.load_dataset`.
    scenario : str
        The scenario shown first, one of the paper's four (the dropdown offers
        :attr:`~ptsmc.problem.dataset.Dataset.paper_scenarios`).
    link : {1, 2}
        The link shown first.

    Returns
    -------
    ipywidgets.interactive
        Display it (end a notebook cell with it). Needs ``ipywidgets`` (imported here only).
    """
    import ipywidgets as w
    from IPython.display import display

    if not isinstance(scenario, str) or scenario not in check_dataset(data).paper_scenarios:
        raise InputError(f"unknown scenario {scenario!r}; the explorer shows one of "
                         f"{', '.join(data.paper_scenarios)}")
    _check_link(link)
    g = default_gains(data)
    style = {"description_width": "initial"}

    def slider(name, label):
        lo, hi, step = SLIDER_RANGES[name]
        return w.FloatSlider(value=g[name], min=lo, max=hi, step=step, description=label,
                             continuous_update=False, style=style)

    lo, hi, step = SLIDER_RANGES["phi"]
    controls = {
        "kp": slider("kp", "kp [N m/rad]"),
        "h": slider("h", "h [N m]"),
        "c": slider("c", "c [1/s]"),
        "phi": w.FloatLogSlider(value=g["phi"], base=10, min=lo, max=hi, step=step,
                                description="phi [rad/s]", readout_format=".3g",
                                continuous_update=False, style=style),
        "scenario": w.Dropdown(options=list(data.paper_scenarios), value=scenario,
                               description="scenario"),
        "link": w.Dropdown(options=[1, 2], value=int(link), description="link"),
    }

    def show(kp, h, c, phi, scenario, link):
        try:
            fig, m = explorer_update(kp, h, c, phi, scenario, link, data=data)
        except ValueError as err:
            print(f"not simulated: {err}")
            return
        display(fig)
        after = data.scenario(scenario).transient
        print(f"proposed law, link {link}: RMS error after {after:g} s = {m['rms'] * 1e3:.4g} mrad, "
              f"chattering index = {m['chattering']:.4g} {METRIC_UNIT['chattering']}, "
              f"peak |tau| = {m['peak_tau']:.4g} {METRIC_UNIT['peak_tau']}")

    return w.interactive(show, **controls)


def _check_link(link) -> None:
    """Refuse a link other than 1 or 2 (a bool or a float is a type error, as for every integer)."""
    if isinstance(link, bool) or not isinstance(link, int):
        raise InputTypeError(f"link must be 1 or 2, got {link!r}")
    if link not in (1, 2):
        raise InputError(f"link must be 1 or 2, got {link!r}")
