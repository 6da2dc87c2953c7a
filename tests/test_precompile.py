"""ptsmc.simulation.simulate.precompile: the kernels of chosen (law, gravity) pairs, ahead of use."""

from __future__ import annotations

import pytest

from ptsmc.errors import InputError
from ptsmc.simulation import kernel
from ptsmc.simulation.simulate import precompile


def _compiled_pairs() -> set[tuple[int, bool]]:
    out = set()
    for sig in kernel.run_group.overloads:
        out.add((sig[0].literal_value, sig[1].literal_value))
    return out


def test_precompile_in_process_compiles_exactly_the_pairs_asked():
    times = precompile(["zero", "pdsmc"], [False], processes=1)
    assert set(times) == {("zero", False), ("pdsmc", False)}
    assert all(t >= 0.0 for t in times.values())
    assert {(4, False), (3, False)} <= _compiled_pairs()


def test_precompile_in_two_processes_returns_every_pair():
    times = precompile("zero", [False, True], processes=2)
    assert set(times) == {("zero", False), ("zero", True)}


@pytest.mark.parametrize("kwargs, match", [
    ({"controllers": ["pid"]}, "controllers must be names from proposed, ctc, smc, pdsmc, zero"),
    ({"controllers": []}, "controllers must be names"),
    ({"gravity": [0]}, "gravity must be a sequence of True/False"),
    ({"gravity": []}, "gravity must be a sequence of True/False"),
    ({"processes": 0}, "processes"),
    ({"processes": 1.5}, "processes"),
])
def test_precompile_bad_input(kwargs, match):
    with pytest.raises(InputError, match=match):
        precompile(**kwargs)
