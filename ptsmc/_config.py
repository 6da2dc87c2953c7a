"""Transitional re-exports (milestone 1 of issue 9 only; removed in milestone 2).

The validators moved to :mod:`ptsmc.validate`, TOML reading and data loading to
:mod:`ptsmc.dataset`. Import from there.
"""

from ptsmc.validate import (  # noqa: F401
    MAX_STEPS,
    as_joint_array,
    check_complete,
    check_keys,
    check_steps,
    finite_float,
    nonnegative_float,
    pair,
    positive_float,
    table,
)
