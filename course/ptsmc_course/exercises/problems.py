"""What the exercises that use the paper's data set share: the Remark 3 gains as a dict.

The data set (the Table 2 arm, the gains, the scenarios, the reference of eq. 67) is loaded at
the edge, in the notebook (``ds = ptsmc.problem.dataset.load_dataset()``), and passed to the checkers
as ``data``; nothing of the paper is typed here.
"""

from __future__ import annotations

from ptsmc.errors import InputTypeError
from ptsmc.problem.controllers import ProposedController

__all__ = ["proposed_gains"]


def proposed_gains(data) -> dict:
    """Return the proposed law's gains of a data set: ``kp``, ``h``, ``c`` (pairs), ``phi``.

    Parameters
    ----------
    data : ptsmc.problem.dataset.Dataset
        The data set (:func:`ptsmc.problem.dataset.load_dataset`); Remark 3's gains for the packaged one.

    Returns
    -------
    dict
    """
    ctrl = data.controller("proposed")
    if not isinstance(ctrl, ProposedController):
        raise InputTypeError(f"the data set's 'proposed' controller is a {type(ctrl).__name__}, "
                         f"not a ProposedController")
    return {"kp": tuple(float(v) for v in ctrl.kp), "h": tuple(float(v) for v in ctrl.h),
            "c": tuple(float(v) for v in ctrl.c), "phi": float(ctrl.phi)}
