"""ptsmc.simulation.simulate.precompile and the kernel's cache discipline.

numba writes a dispatcher's cache index without a lock, so two processes compiling different
signatures of one dispatcher at once can pair an index entry with the other's code. ``precompile``
compiles the lane loops of each gravity flag in their own process; the tests below check that the
two groups share no dispatcher, that the kernel's cache lock really excludes a second process, and
that ``precompile`` leaves a kernel that runs.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from ptsmc.errors import InputError
from ptsmc.simulation._engine import cache, kernel
from ptsmc.simulation.simulate import precompile


def _run(code: str, timeout: float = 120.0) -> str:
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                         text=True, timeout=timeout)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_precompile_in_process_leaves_a_kernel_that_runs(proposed_row):
    seconds = precompile(processes=1)
    assert seconds >= 0.0
    assert kernel._run_block.overloads, "precompile did not compile or load _run_block"


def test_a_cached_kernel_is_loaded_without_the_second_process():
    precompile(processes=1)  # the kernel is in the cache from here on
    out = _run("""
        import concurrent.futures
        def refuse(*args, **kwargs):
            raise AssertionError("a process pool was started for a cached kernel")
        concurrent.futures.ProcessPoolExecutor = refuse
        from ptsmc.simulation._engine import cache, kernel
        kernel.compile_kernel(2)
        print(bool(kernel._run_block.overloads))
    """)
    assert out.strip() == "True"


_GROUPS = """
    from numba.core.registry import CPUDispatcher
    from ptsmc.simulation._engine import kernel

    def signatures():
        return {n: len(f.overloads) for n, f in vars(kernel).items()
                if isinstance(f, CPUDispatcher) and f.overloads}

    kernel.compile_leaves(False)
    flat = signatures()
    kernel.compile_leaves(True)
    grown = [n for n, k in signatures().items() if k > flat.get(n, 0)]
    print(" ".join(sorted(flat)))
    print(" ".join(sorted(grown)))
    print(sorted(s[0].literal_value for s in kernel._law_pass_flat.overloads))
    print(sorted(s[0].literal_value for s in kernel._law_pass_grav.overloads))
"""


@pytest.fixture(scope="module")
def leaf_groups():
    """In a fresh process, per gravity flag: (the dispatchers its group gave a new signature, the
    law codes of its law pass); the gravity group runs second."""
    flat, grav, codes_flat, codes_grav = _run(_GROUPS).splitlines()
    return {False: (set(flat.split()), codes_flat), True: (set(grav.split()), codes_grav)}


def test_the_two_leaf_groups_compile_disjoint_dispatchers(leaf_groups):
    """The property that makes the two-process precompile safe: no dispatcher in both groups.

    Only a new signature of a shared dispatcher is unsafe (the same signature is the same cache
    entry, written with the same code): the gravity group, run second in one process, must add
    signatures to its own two dispatchers only."""
    flat, grav = leaf_groups[False][0], leaf_groups[True][0]
    assert {"_law_pass_flat", "_stage_arm_flat"} <= flat
    assert {"_law_pass_grav", "_stage_arm_grav", "_metrics_pass", "_combine"} <= grav
    assert not flat & grav, f"dispatchers given a signature by both groups: {sorted(flat & grav)}"


def test_each_group_compiles_the_law_passes_its_blocks_run(leaf_groups):
    """Without gravity every law; with gravity the model-based ones (the others run their pass
    without gravity: see test_model_free_laws_ignore_the_gravity_of_the_model)."""
    assert leaf_groups[False][1] == str(sorted(kernel.CODES.values()))
    assert leaf_groups[True][1] == str(sorted(kernel.MODEL_BASED))


def test_model_free_laws_ignore_the_gravity_of_the_model(rng):
    """What lets a gravity block run a model-free law's pass without gravity: the law's torque does
    not depend on the nominal gravity nor on cos q1, cos(q1 + q2); a model-based law's does."""
    from ptsmc.problem.controllers import CODES, control_from_trig

    g = rng.uniform(1.0, 50.0, 8)
    n = rng.uniform(0.1, 10.0, 9)
    x = rng.uniform(-1.0, 1.0, (12, 16))  # s2 c2 c1 c12 w1 w2 e1 e2 de1 de2 ddqd1 ddqd2
    for name, code in CODES.items():
        flat = control_from_trig(code, g, n, None, *x[:2], 0.0 * x[2], 0.0 * x[3], *x[4:])
        grav = control_from_trig(code, g, n, 9.81, *x)
        same = all(np.array_equal(a, b) for a, b in zip(flat, grav, strict=True))
        assert same == (code not in kernel.MODEL_BASED), name


def test_cache_lock_makes_a_second_process_wait():
    waiter = """
        import sys, time
        from ptsmc.simulation._engine import cache, kernel
        print("ready", flush=True)
        t0 = time.perf_counter()
        with cache.cache_lock():
            print(time.perf_counter() - t0, flush=True)
    """
    with cache.cache_lock():
        proc = subprocess.Popen([sys.executable, "-c", textwrap.dedent(waiter)],
                                stdout=subprocess.PIPE, text=True)
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(0.5)
        assert proc.poll() is None, "the second process did not wait for the lock"
    waited = float(proc.communicate(timeout=60)[0])
    assert waited > 0.4


def test_compile_leaves_rejects_a_non_bool():
    from ptsmc.errors import InputTypeError

    with pytest.raises(InputTypeError, match="grav must be a bool, got 1"):
        kernel.compile_leaves(1)


def test_every_law_code_runs_its_own_law(plant, controllers, scenarios):
    """The run-time dispatch (kernel._law_any) sends each code to its own law: the kernel's first
    torque of every law equals the numpy law at the initial state."""
    from ptsmc.simulation.rows import Row
    from ptsmc.simulation.simulate import simulate

    rows = [Row(plant, c, scenarios["nominal"]) for c in controllers.values()]
    res = simulate(rows, duration=0.01)
    taus = []
    for i, c in enumerate(controllers.values()):
        x0 = res.x[i, 0]
        tau = c.torque(0.0, x0[:2], x0[2:], res.qd[0], res.dqd[0], res.ddqd[0])
        np.testing.assert_allclose(res.tau[i, 0], tau, rtol=1e-12, atol=1e-12, err_msg=c.name)
        taus.append(tuple(tau))
    assert len(set(taus)) == len(taus), "two laws gave the same first torque: the check is void"


@pytest.mark.parametrize("processes", [0, 1.5, "2", -1])
def test_precompile_bad_input(processes):
    with pytest.raises(InputError, match="processes"):
        precompile(processes=processes)
