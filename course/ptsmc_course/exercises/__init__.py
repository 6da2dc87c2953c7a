"""Self-checking exercises of notebooks 07 and 08: one checker module per exercise.

Each ``check_*`` function takes the notebook's answers (functions and values), recomputes the
expected answer with the package (never with the student's code), and either prints one line
``Exercise N: correct`` or raises :class:`ExerciseError` with one line naming the answer, the
expected value with its tolerance, and a hint ("M12 at q2 = 0 should be 0.8, got 0.32 -- check the
cos q2 term"). With ``graded=True`` (the autograder's tests) the expected value is left out of the
message. A stub (``...``, ``None`` or a function that raises ``NotImplementedError``) gets "fill
in the cell above" or "not written yet". Where the student writes a function, the autograder's
hidden test calls it on inputs the notebook does not use (``hidden=True``, ``extra_*``).

========  ==========================================  ============================  =====================
exercise  the student provides                        checker                       module
========  ==========================================  ============================  =====================
1         ``M_of(q2)``, ``M_bounds_of(lo, hi)``       :func:`check_inertia_bounds`  :mod:`.ex1_inertia`
2         ``proposed_torque(t, q, ..., phi)``         :func:`check_proposed_law`    :mod:`.ex2_law`
3         ``A_new(kp)``, ``A_new_poles``,             :func:`check_not_hurwitz`     :mod:`.ex3_hurwitz`
          ``any_hurwitz``
4         ``lyapunov_lmi(A, eps)`` (eq. 31-35)        :func:`check_lyapunov_lmi`    :mod:`.ex4_lyapunov`
5         ``smallest_h(traj, kp, c)``,                :func:`check_smallest_h`      :mod:`.ex5_condition18`
          ``h_paper_enough`` (eq. 18)
6         ``phi_choice``, ``rms_choice``,             :func:`check_boundary_layer`  ``.ex6_boundary_layer``
          ``chat_choice``
7         ``ctc_torque``, ``ctc_kp``, ``ctc_kv``       :func:`check_ctc`             :mod:`.ex7_own_law`
8         ``lowest_rate(gains, q2, delay)``,          :func:`check_lowest_rate`     :mod:`.ex8_digital`
          ``f_min``, ``f_min_delay``, ``q2_worst``
========  ==========================================  ============================  =====================

Shared: :mod:`.feedback` (the error type, the message format, stub and shape checks),
:mod:`.controller_check` (any controller function against a reference law on random states),
:mod:`.problems` (the Remark 3 gains of a data set). Checkers that need the paper's arm, gains
or scenarios take the data set as ``data`` (``ptsmc.problem.dataset.load_dataset()``).
"""

from ptsmc_course.exercises.controller_check import check_controller, random_states
from ptsmc_course.exercises.ex1_inertia import (
    EX1_ARM,
    EX1_HIDDEN_RANGES,
    EX1_Q2_RANGE,
    check_inertia_bounds,
)
from ptsmc_course.exercises.ex2_law import (
    EX2_HIDDEN_GAINS,
    EX2_OTHER_GAINS,
    check_proposed_law,
    proposed_variants,
)
from ptsmc_course.exercises.ex3_hurwitz import EX3_KP_GRID, a_new, check_not_hurwitz
from ptsmc_course.exercises.ex4_lyapunov import EX4_A, EX4_EPS, EX4_HIDDEN_A, check_lyapunov_lmi
from ptsmc_course.exercises.ex5_condition18 import (
    EX5_HIDDEN_LAW,
    EX5_HIDDEN_OFFSET,
    EX5_START_OFFSET,
    Trajectory,
    check_smallest_h,
    exercise5_q0,
    exercise5_trajectory,
    h_min_condition18,
)
from ptsmc_course.exercises.ex6_boundary_layer import (
    EX6_CHATTERING_MAX,
    EX6_METRIC_RTOL,
    EX6_RMS_MAX,
    EX6_SEED,
    boundary_layer_metrics,
    check_boundary_layer,
)
from ptsmc_course.exercises.ex7_own_law import (
    EX7_DT,
    check_ctc,
    ctc_variants,
    goal_metrics,
    law_metrics,
    metrics_table_with,
    simulate_law,
)
from ptsmc_course.exercises.ex8_digital import (
    EX8_GAINS,
    EX8_HIDDEN_GAINS,
    EX8_Q2_RANGE,
    EX8_RTOL,
    check_lowest_rate,
    exercise8_answer,
    exercise8_controller,
)
from ptsmc_course.exercises.feedback import ExerciseError, Feedback
from ptsmc_course.exercises.problems import proposed_gains

__all__ = [
    "ExerciseError", "Feedback", "check_controller", "random_states",
    "EX1_ARM", "EX1_Q2_RANGE", "EX1_HIDDEN_RANGES", "check_inertia_bounds",
    "EX2_OTHER_GAINS", "EX2_HIDDEN_GAINS", "proposed_variants", "check_proposed_law",
    "EX3_KP_GRID", "a_new", "check_not_hurwitz",
    "EX4_A", "EX4_EPS", "EX4_HIDDEN_A", "check_lyapunov_lmi",
    "EX5_START_OFFSET", "EX5_HIDDEN_OFFSET", "EX5_HIDDEN_LAW", "Trajectory", "exercise5_q0",
    "exercise5_trajectory", "h_min_condition18", "check_smallest_h",
    "EX6_RMS_MAX", "EX6_CHATTERING_MAX", "EX6_SEED", "EX6_METRIC_RTOL",
    "boundary_layer_metrics", "check_boundary_layer",
    "EX7_DT", "simulate_law", "law_metrics", "metrics_table_with", "ctc_variants",
    "goal_metrics", "check_ctc",
    "EX8_GAINS", "EX8_HIDDEN_GAINS", "EX8_Q2_RANGE", "EX8_RTOL", "exercise8_controller",
    "exercise8_answer", "check_lowest_rate",
    "proposed_gains",
]
