"""Figure of the gain design (notebook 09): the trade-off of sample rate against tracking error.

Same conventions as :mod:`ptsmc.figures.digital`: the function builds and returns a
:class:`matplotlib.figure.Figure` (no ``pyplot`` state); the data folder's gains keep the proposed
law's colour, line and marker (:data:`ptsmc.figures.style.CONTROLLER_STYLES`), the designed gains
are black, dashed, with square markers, so that the two read apart in greyscale; every axis names
its quantity and unit.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.figure import Figure

from ptsmc.errors import InputError
from ptsmc.figures.style import CONTROLLER_STYLES
from ptsmc.simulation.metrics import worse_of_joints

__all__ = ["DESIGN_STYLE", "rate_tradeoff_figure"]

#: the designed gains' line (the data folder's gains keep the proposed law's style)
DESIGN_STYLE = {"color": "black", "linestyle": (0, (5, 2)), "marker": "s"}
_DELAYS = {0: "no computation delay", 1: "one-sample delay"}


def rate_tradeoff_figure(study: Mapping, *, base_limit: float | None = None,
                         base_phi: float | None = None, mark_rate: float | None = None,
                         chatter_level: float | None = None) -> Figure:
    """Tracking error, chattering and boundary layer against the sample rate, designed and given.

    (a) the RMS tracking error after the transient (worse joint) of the gains designed at each
    rate and of the data folder's gains run at that rate; (b) their chattering index, worse link;
    (c) the designed phi, filled where the sampled loop's gain margin set it, open where the
    simulator's RK4 step did. Logarithmic axes.

    Parameters
    ----------
    study : mapping
        From :func:`ptsmc.audit.design_report.rate_tradeoff`.
    base_limit : float, optional
        The data folder's gains' lowest stable rate [Hz] (a grey dotted vertical).
    base_phi : float, optional
        The data folder's phi [rad/s] (a horizontal line in (c)).
    mark_rate : float, optional
        A rate to mark with a thin vertical (the design's) [Hz].
    chatter_level : float, optional
        The ledger's "chatters" level [N m/s] (``thresholds.toml``), a horizontal line in (b).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.ticker import FixedLocator, NullFormatter

    need = ("rates", "phi", "set_by_phi", "design", "base")
    missing = [k for k in need if k not in study]
    if missing:
        raise InputError(f"study must be a rate_tradeoff result; missing {', '.join(missing)}")
    r = np.asarray(study["rates"], float)
    styles = {"design": (DESIGN_STYLE, "designed at each rate"),
              "base": (CONTROLLER_STYLES["proposed"], "data folder's gains (Remark 3)")}
    fig = Figure(figsize=(12.0, 4.0), layout="constrained")
    ax, cx, bx = fig.subplots(1, 3)
    for who, (st, label) in styles.items():
        ok = ~np.asarray(study[who]["failed"], bool)
        kw = {"color": st["color"], "linestyle": st["linestyle"], "marker": st["marker"],
              "markerfacecolor": "white", "label": label}
        ax.plot(r[ok], 1e3 * np.asarray(study[who]["worse"])[ok], **kw)
        cx.plot(r[ok], worse_of_joints(study[who]["chattering"])[ok], **kw)
        if (~ok).any():
            for a in (ax, cx):
                a.plot(r[~ok], np.full((~ok).sum(), a.get_ylim()[1]), "x", color=st["color"],
                       label=f"{label}: diverged")
    set_by = np.array(study["set_by_phi"])
    phi = np.asarray(study["phi"], float)
    bx.plot(r, phi, color="black", linestyle=DESIGN_STYLE["linestyle"], lw=1.0)
    for cond, face, label in (("sampled", "black", "set by the sampled loop's gain margin"),
                              ("step", "white", "set by the simulator's RK4 step")):
        sel = set_by == cond
        if sel.any():
            bx.plot(r[sel], phi[sel], DESIGN_STYLE["marker"], color="black",
                    markerfacecolor=face, label=label)
    if base_phi is not None:
        st = CONTROLLER_STYLES["proposed"]
        bx.axhline(base_phi, color=st["color"], linestyle=st["linestyle"], lw=1.0,
                   label=f"data folder's phi = {base_phi:g} rad/s")
    if chatter_level is not None:
        cx.axhline(chatter_level, color="0.4", ls=(0, (1, 2)), lw=1.0,
                   label=f"'chatters' (the ledger's level, {chatter_level:g} N m/s)")
        cx.legend(fontsize=7.5, loc="best")
    delay = _DELAYS.get(study.get("delay"), "")
    for a in (ax, cx, bx):
        if base_limit is not None:
            a.axvline(base_limit, color="0.55", ls=":", lw=1.2,
                      label=f"data folder's gains: lowest stable rate, {base_limit:.0f} Hz")
        if mark_rate is not None:
            a.axvline(mark_rate, color="0.3", ls="-", lw=0.8, alpha=0.6)
        a.set_xscale("log")
        a.set_yscale("log")
        a.xaxis.set_major_locator(FixedLocator(r))
        a.xaxis.set_minor_formatter(NullFormatter())
        a.set_xticks(r, [f"{x:g}" for x in r])
        a.set_xlabel(f"sample rate [Hz] ({delay})")
        a.grid(True, which="major", alpha=0.3)
    ax.set_ylabel("RMS error after the transient, worse joint [mrad]")
    cx.set_ylabel("chattering index, worse link [N m/s]")
    bx.set_ylabel(r"designed boundary layer $\phi$ [rad/s]")
    for a, t in zip((ax, cx, bx), ("(a) tracking error", "(b) chattering", "(c) boundary layer"),
                    strict=True):
        a.set_title(t, fontsize=10)
    ax.legend(fontsize=7.5, loc="best")
    bx.legend(fontsize=7.5, loc="best")
    return fig
