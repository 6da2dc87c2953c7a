r"""What every exercise checker shares: one failure type, one message format, input checks.

A checker either prints one line ``Exercise N: correct`` or raises :class:`ExerciseError` whose
message is one line ``Exercise N: <what> should be <expected>, got <value> -- <hint>``. In a
notebook the error shows as that line only (IPython calls :meth:`ExerciseError._render_traceback_`
instead of printing a traceback into the package); under otter-grader's exception-based tests it
is the test's failure message.

**Graded mode.** Every checker takes ``graded: bool = False``. With ``graded=True`` (what the
otter-grader tests of the notebooks use) a wrong answer gets the same message without the expected
value: ``Exercise N: <what> is not right (got <value>) -- <hint>``, so the feedback helps without
giving the answer away. Messages about the form of an answer (a missing answer, a wrong shape or
type) are the same in both modes.

**Stubs.** The student edition has skeletons: functions whose body raises
``NotImplementedError`` and variables set to ``...`` (Ellipsis). :meth:`Feedback.given` and
:meth:`Feedback.call` turn both (and ``None``) into "fill in the cell above" messages.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ptsmc.errors import InputError

__all__ = ["ExerciseError", "Feedback", "fmt", "close", "RTOL", "ATOL"]

#: default relative tolerance of the numeric comparisons (stated in each exercise's text)
RTOL = 1e-6
#: absolute floor of the numeric comparisons
ATOL = 1e-9


class ExerciseError(AssertionError):
    """A notebook answer is missing or wrong; the message names the exercise and the variable.

    An ``AssertionError`` so that test runners count it as a failure, not an error. IPython shows
    only the message (no traceback into ptsmc): see :meth:`_render_traceback_`.
    """

    def _render_traceback_(self) -> list[str]:
        """Return the lines IPython shows instead of a traceback: the one-line message."""
        return [str(self)]


def fmt(x) -> str:
    """Short, one-line number or array format for messages (6 significant digits).

    Parameters
    ----------
    x : object
        A number, an array_like, or anything printable.

    Returns
    -------
    str
    """
    try:
        arr = np.asarray(x)
    except Exception:  # noqa: BLE001 -- anything the student passed must be printable
        return repr(x)
    if arr.dtype == object:
        return repr(x)
    if arr.ndim == 0:
        v = arr.item()
        return f"{v:.6g}" if isinstance(v, float | int | complex) and not isinstance(v, bool) \
            else repr(v)
    if np.iscomplexobj(arr):
        arr = np.round(arr, 6)
    if arr.dtype.kind in "biufc":
        arr = arr + 0  # -0.0 -> 0.0
    text = np.array2string(arr, precision=6, separator=", ", max_line_width=10_000,
                           threshold=12)
    return text.replace("\n", "")


def close(a, b, rtol: float = RTOL, atol: float = ATOL) -> bool:
    """Test ``|a - b| <= atol + rtol |b|`` elementwise, for all elements (shapes broadcast).

    Parameters
    ----------
    a, b : array_like
        The value and the reference.
    rtol, atol : float
        Relative and absolute tolerance.

    Returns
    -------
    bool
    """
    a, b = np.asarray(a), np.asarray(b)
    return bool(np.all(np.abs(a - b) <= atol + rtol * np.abs(b)))


class Feedback:
    """Message builder of one exercise.

    Parameters
    ----------
    number : int
        The exercise number, the prefix of every message (``Exercise N: ...``).
    graded : bool
        Graded mode: :meth:`fail` leaves the expected value out of the message.

    Examples
    --------
    >>> fb = Feedback(1, graded=False)
    >>> fb.fail("M11", want=3.44, got=2.0, hint="check the cos term")
    Traceback (most recent call last):
    ...
    ptsmc_course.exercises.feedback.ExerciseError: Exercise 1: M11 should be 3.44, got 2 -- ...
    """

    def __init__(self, number: int, graded: bool = False):
        if isinstance(number, bool) or not isinstance(number, int) or number < 1:
            raise InputError(f"number must be an integer >= 1, got {number!r}")
        if not isinstance(graded, bool | np.bool_):
            raise InputError(f"graded must be True or False, got {graded!r}")
        self.number = number
        self.graded = bool(graded)

    # -- messages --------------------------------------------------------------------------

    def error(self, text: str) -> ExerciseError:
        """Build an :class:`ExerciseError` ``Exercise N: text`` (about the form of an answer).

        Parameters
        ----------
        text : str
            The message after the prefix.

        Returns
        -------
        ExerciseError
        """
        return ExerciseError(f"Exercise {self.number}: {text}")

    def problem(self, text: str):
        """Raise ``Exercise N: text``: a message with no expected value in it (both modes).

        Parameters
        ----------
        text : str
            The message after the prefix.
        """
        raise self.error(text)

    def fail(self, what: str, *, want, got=None, hint: str = "", why: str = ""):
        """Raise: ``what`` should be ``want``, got ``got`` -- ``hint``.

        Parameters
        ----------
        what : str
            The quantity, named as in the notebook (``"M_bounds['m11'][0]"``).
        want : object or str
            The expected value (a number, an array or a ready string); left out in graded mode.
        got : object, optional
            The student's value (shown in both modes).
        hint : str
            What to look at; must not contain the expected value (graded mode shows it).
        why : str
            Text that explains ``want`` and may contain it (``": det(sI - A) = ..."``); dropped
            in graded mode.
        """
        want_s = want if isinstance(want, str) else fmt(want)
        got_s = "" if got is None else f", got {got if isinstance(got, str) else fmt(got)}"
        tail = f" -- {hint}" if hint else ""
        if self.graded:
            got_g = "" if got is None else f" (got {got if isinstance(got, str) else fmt(got)})"
            raise self.error(f"{what} is not right{got_g}{tail}")
        raise self.error(f"{what} should be {want_s}{why}{got_s}{tail}")

    def ok(self) -> None:
        """Print ``Exercise N: correct``."""
        print(f"Exercise {self.number}: correct")

    # -- input checks ----------------------------------------------------------------------

    def given(self, name: str, value, expect: str = ""):
        """Return ``value``, or raise if it is still a stub (``None`` or ``...``).

        Parameters
        ----------
        name : str
            The variable's name in the notebook.
        value : object
            The student's value.
        expect : str
            What the answer should be (``"a dict {'m11': (lo, hi), ...}"``), for the message.

        Returns
        -------
        object
            ``value``.
        """
        if value is None or value is Ellipsis:
            what = "None" if value is None else "still ..."
            extra = f" (expected {expect})" if expect else ""
            self.problem(f"{name} is {what} -- fill in the cell above{extra}")
        return value

    def call(self, name: str, fn: Callable, *args, where: str = "", **kwargs):
        """Call the student's function; a stub or an exception becomes one clear message.

        Parameters
        ----------
        name : str
            The function's name in the notebook.
        fn : callable
            The student's function.
        *args, **kwargs
            Its arguments.
        where : str
            The call, for messages (``"on a batch of shape (200, 2)"``).

        Returns
        -------
        object
            What ``fn`` returned.
        """
        self.given(name, fn, "a function")
        if not callable(fn):
            self.problem(f"{name} should be a function, got {type(fn).__name__}")
        at = f" {where}" if where else ""
        try:
            return fn(*args, **kwargs)
        except ExerciseError:
            raise
        except NotImplementedError as exc:
            note = f" ({exc})" if str(exc) else ""
            self.problem(f"{name} is not written yet: it raises NotImplementedError{note} -- "
                         f"replace the raise line with your code")
        except Exception as exc:  # noqa: BLE001 -- the student's code failed: say where
            self.problem(f"calling {name}{at} raised {type(exc).__name__}: {exc}")

    def array(self, name: str, value, shape=None, dtype=float, expect: str = "") -> np.ndarray:
        """Return ``value`` as a finite numeric array of ``shape``, or raise naming the shape.

        Parameters
        ----------
        name : str
            The variable's name in the notebook.
        value : array_like
            The student's value.
        shape : tuple of int, optional
            The expected shape.
        dtype : type
            ``float`` or ``complex``.
        expect : str
            What the answer should be, for the stub message.

        Returns
        -------
        ndarray
        """
        self.given(name, value, expect or (f"an array of shape {shape}" if shape else ""))
        try:
            arr = np.asarray(value, dtype=dtype)
        except (TypeError, ValueError):
            shp = f" of shape {shape}" if shape is not None else ""
            self.problem(f"{name} should be a numeric array{shp}, got {type(value).__name__} "
                         f"{fmt(value)}")
        if shape is not None and arr.shape != tuple(shape):
            self.problem(f"{name} should have shape {tuple(shape)}, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            self.problem(f"{name} should be finite, got {fmt(arr)}")
        return arr

    def scalar(self, name: str, value, unit: str = "") -> float:
        """Return ``value`` as a finite float (not a bool), or raise.

        Parameters
        ----------
        name : str
            The variable's name in the notebook.
        value : object
            The student's value.
        unit : str
            Its unit, for messages.

        Returns
        -------
        float
        """
        self.given(name, value, f"a number{f' [{unit}]' if unit else ''}")
        try:
            if isinstance(value, bool | np.bool_):
                raise TypeError
            v = float(value)
        except (TypeError, ValueError):
            self.problem(f"{name} should be a number{f' [{unit}]' if unit else ''}, got "
                         f"{value!r}")
        if not math.isfinite(v):
            self.problem(f"{name} should be finite, got {v}")
        return v

    def boolean(self, name: str, value) -> bool:
        """Return ``value`` as a bool (Python or numpy), or raise.

        Parameters
        ----------
        name : str
            The variable's name in the notebook.
        value : object
            The student's value.

        Returns
        -------
        bool
        """
        self.given(name, value, "True or False")
        if not isinstance(value, bool | np.bool_):
            self.problem(f"{name} should be True or False, got {value!r}")
        return bool(value)
