r"""python-control interop: the arm, the controllers and eq. (67) as ``ct.nlsys`` systems.

Signal names (shared by every system here, so that :func:`control.interconnect` wires them by name):

=============================================  ==========================================
signal                                         meaning
=============================================  ==========================================
``q1, q2`` [rad], ``dq1, dq2`` [rad/s]          joint angles and velocities (plant states)
``tau1, tau2`` [N m]                            joint torques (controller output)
``d1, d2`` [N m]                                external disturbance (optional plant input)
``qd1, qd2, dqd1, dqd2, ddqd1, ddqd2``          reference of eq. (67) and its derivatives
=============================================  ==========================================

The systems wrap the package's numpy API (:meth:`ptsmc.problem.plant.Plant.forward_dynamics`,
:meth:`ptsmc.problem.controllers.Controller.torque`, :class:`ptsmc.problem.reference.Reference`): there is no
second copy of the equations. Measurement noise is not modelled here; to corrupt the feedback,
insert a summing block between the plant's outputs and the controller's inputs.

Examples
--------
>>> import control as ct
>>> from ptsmc.problem.dataset import load_dataset
>>> ds = load_dataset()
>>> sys = closed_loop(ds.controllers["proposed"], ds.plant, reference=ds.reference)
>>> resp = ct.input_output_response(sys, [0.0, 1.0], 0, [0.3, 0.4, 0.0, 0.0])  # doctest: +SKIP
"""

from __future__ import annotations

import control as ct
import numpy as np

from ptsmc._util.validate import instance
from ptsmc.errors import InputTypeError
from ptsmc.problem.controllers import Controller
from ptsmc.problem.plant import Plant
from ptsmc.problem.reference import Reference

__all__ = [
    "STATE_NAMES",
    "TORQUE_NAMES",
    "DISTURBANCE_NAMES",
    "REFERENCE_NAMES",
    "plant_system",
    "controller_system",
    "reference_system",
    "closed_loop",
]

STATE_NAMES = ("q1", "q2", "dq1", "dq2")
TORQUE_NAMES = ("tau1", "tau2")
DISTURBANCE_NAMES = ("d1", "d2")
REFERENCE_NAMES = ("qd1", "qd2", "dqd1", "dqd2", "ddqd1", "ddqd2")


def plant_system(plant: Plant, *, disturbance: bool = False, name: str = "plant") -> ct.NonlinearIOSystem:
    """Return the arm of eq. (1), (66) as a python-control system.

    ``x' = (q', M(q)^-1 (tau + d - N(q, q') - F(q')))``; the outputs are the state.

    Parameters
    ----------
    plant : Plant
        The (possibly perturbed) arm.
    disturbance : bool
        Add the inputs ``d1, d2`` [N m] (scenario 3).
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``tau1, tau2`` (+ ``d1, d2``), states and outputs ``q1, q2, dq1, dq2``.
    """
    instance(plant, Plant, "plant")
    inputs = TORQUE_NAMES + (DISTURBANCE_NAMES if disturbance else ())

    def update(t, x, u, params):
        d = u[2:4] if disturbance else None
        acc = plant.forward_dynamics(x[:2], x[2:], u[:2], d)
        return np.concatenate([x[2:], acc])

    def output(t, x, u, params):
        return np.asarray(x, dtype=float)

    return ct.nlsys(update, output, inputs=list(inputs), states=list(STATE_NAMES),
                    outputs=list(STATE_NAMES), name=name)


def controller_system(controller: Controller, *, name: str | None = None) -> ct.NonlinearIOSystem:
    """Return a control law of :mod:`ptsmc.problem.controllers` as a static python-control system.

    Parameters
    ----------
    controller : Controller
        Any ptsmc controller (proposed eq. 8, CTC, SMC, PD-SMC, zero).
    name : str, optional
        System name (default ``controller.name``).

    Returns
    -------
    control.NonlinearIOSystem
        No states; inputs ``q1, q2, dq1, dq2`` (measured) and ``qd1, qd2, dqd1, dqd2, ddqd1,
        ddqd2`` (reference), outputs ``tau1, tau2`` = ``controller.torque(t, q, dq, qd, dqd, ddqd)``.
    """
    instance(controller, Controller, "controller")

    def output(t, x, u, params):
        u = np.asarray(u, dtype=float)
        return controller.torque(t, u[0:2], u[2:4], u[4:6], u[6:8], u[8:10])

    return ct.nlsys(None, output, inputs=list(STATE_NAMES + REFERENCE_NAMES),
                    outputs=list(TORQUE_NAMES), name=controller.name if name is None else name)


def reference_system(reference: Reference, *,
                     name: str = "reference") -> ct.NonlinearIOSystem:
    """Return the desired trajectory of eq. (67) as a static, input-free python-control system.

    Outputs ``qd1, qd2, dqd1, dqd2, ddqd1, ddqd2`` at time t.

    Parameters
    ----------
    reference : Reference
        Eq. (67) (``load_dataset().reference``).
    name : str
        The system's name.

    Returns
    -------
    control.NonlinearIOSystem
    """
    if not isinstance(reference, Reference):
        raise InputTypeError(f"reference must be a Reference, got {type(reference).__name__}")

    def output(t, x, u, params):
        return np.concatenate(reference(t))

    return ct.nlsys(None, output, inputs=0, outputs=list(REFERENCE_NAMES), name=name)


def closed_loop(controller: Controller, plant: Plant, *, reference: Reference,
                disturbance: bool = False, name: str = "closed_loop") -> ct.InterconnectedSystem:
    """Join reference, controller and plant by ``ct.interconnect`` (signals wired by name).

    Parameters
    ----------
    controller : Controller
    plant : Plant
        The real arm (the controller keeps its own nominal model).
    reference : Reference
        The desired trajectory, eq. (67) (``load_dataset().reference``).
    disturbance : bool
        Expose the plant's ``d1, d2`` as the closed loop's inputs (otherwise it has none).

    Returns
    -------
    control.InterconnectedSystem
        States ``plant.q1 ... plant.dq2``; outputs ``q1, q2, dq1, dq2, tau1, tau2``; inputs
        ``d1, d2`` or none. Simulate with ``ct.input_output_response(sys, T, U, x0)``.
    """
    syslist = [reference_system(reference), controller_system(controller, name="controller"),
               plant_system(plant, disturbance=disturbance)]
    inplist = list(DISTURBANCE_NAMES) if disturbance else []
    return ct.interconnect(syslist, inplist=inplist, inputs=inplist,
                           outlist=list(STATE_NAMES + TORQUE_NAMES),
                           outputs=list(STATE_NAMES + TORQUE_NAMES), name=name)
