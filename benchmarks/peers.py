"""The peers ptsmc is measured against, each on the closed loop of the C references.

The closed loop (``../shared/bench/limit_rk4.c``): the proposed law (kp 5, h 55, c 5, phi 0.05)
on the Table 2 arm (m1 10, m2 1, L1 = L2 = 1, viscous 0.1, Coulomb 0.1, no gravity) with masses
and lengths scaled 1.0 .. 1.1 across the rows, from q = (0.3, 0.4), 5 s at dt = 1 ms, eq. (67)'s
reference. Each function returns trajectory-steps per second (rows x 1 ms steps / wall time) of
one run; the caller takes the best of several, back to back with ptsmc.

* :func:`c_rate`: a compiled C reference (``limit_rk4.c``, scalar; ``limit_simd.c``, SIMD
  batch; one OpenMP thread unless ``threads``), built with the lines in their headers.
* :func:`jax_rate`: JAX, ``jit`` of ``vmap`` over the rows of a ``lax.scan`` over the RK4 steps,
  float64 on the CPU (``pip install jax``).
* :func:`mujoco_rate`: MuJoCo (``pip install mujoco mjbatch``): the arm as an MJCF model (point
  masses at the link ends, joint damping, Coulomb friction in the applied torque), MuJoCo's RK4 at
  1 ms, every row a simulation of an ``mjbatch.Batch`` stepped on its C++ thread pool, the law
  evaluated in numpy once per step for the whole batch: what a robotics user would write.
* :func:`scipy_rate`: scipy ``solve_ivp`` (RK45, rtol = atol = 1e-6) on ptsmc's own right-hand
  side, in equivalent 1 ms steps per second.

A peer whose package is missing returns None (the table says "not installed").
"""

from __future__ import annotations

import os
import re
import subprocess
import time

DURATION = 5.0
DT = 1e-3
STEPS = round(DURATION / DT)
KP, H, C, PHI = 5.0, 55.0, 5.0, 0.05
M1, M2, L1, L2, VISC, COUL = 10.0, 1.0, 1.0, 1.0, 0.1, 0.1


def c_rate(binary: str, n: int, threads: int = 1) -> float | None:
    """Trajectory-steps/s of a C reference on n rows (None: no such binary)."""
    if not binary or not os.path.exists(binary):
        return None
    out = subprocess.run([binary, str(n)], capture_output=True, text=True, check=True,
                         env={**os.environ, "OMP_NUM_THREADS": str(threads)}).stdout
    m = re.search(r"([0-9.eE+]+) trajectory-steps/s", out)
    if not m:
        raise RuntimeError(f"cannot read the throughput from {binary}: {out!r}")
    return float(m.group(1))


def jax_rate(n: int, repeat: int = 2) -> float | None:
    """Trajectory-steps/s of JAX jit+vmap+scan (float64, CPU) on n rows; best of ``repeat``."""
    try:
        import jax
    except ImportError:
        return None
    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp

    def f(t, x, k):
        a1, a2 = 0.3 + 0.1 * jnp.sin(t), 0.3 + 0.1 * jnp.cos(t)
        b1, b2 = 0.1 * jnp.cos(t), -0.1 * jnp.sin(t)
        e1, e2, de1, de2 = a1 - x[0], a2 - x[1], b1 - x[2], b2 - x[3]
        t1 = KP * e1 + H * jnp.clip((de1 + C * e1) / PHI, -1.0, 1.0)
        t2 = KP * e2 + H * jnp.clip((de2 + C * e2) / PHI, -1.0, 1.0)
        m1, m2, l1, l2 = M1 * k, M2 * k, L1 * k, L2 * k
        c2, s2 = jnp.cos(x[1]), jnp.sin(x[1])
        a = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2 * m2 * l1 * l2 * c2
        b = m2 * l2 * l2 + m2 * l1 * l2 * c2
        d = m2 * l2 * l2
        n1 = -m2 * l1 * l2 * (2 * x[2] * x[3] + x[3] * x[3]) * s2
        n2 = m2 * l1 * l2 * x[2] * x[2] * s2
        r1 = t1 - n1 - VISC * x[2] - COUL * jnp.sign(x[2])
        r2 = t2 - n2 - VISC * x[3] - COUL * jnp.sign(x[3])
        det = a * d - b * b
        return jnp.stack([x[2], x[3], (d * r1 - b * r2) / det, (a * r2 - b * r1) / det])

    def trajectory(k):
        def step(x, i):
            t = i * DT
            k1 = f(t, x, k)
            k2 = f(t + DT / 2, x + DT / 2 * k1, k)
            k3 = f(t + DT / 2, x + DT / 2 * k2, k)
            k4 = f(t + DT, x + DT * k3, k)
            return x + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4), None
        x, _ = jax.lax.scan(step, jnp.array([0.3, 0.4, 0.0, 0.0]), jnp.arange(STEPS))
        return x

    run = jax.jit(jax.vmap(trajectory))
    scale = 1.0 + 0.1 * jnp.arange(n) / n
    run(scale).block_until_ready()  # compile
    best = 0.0
    for _ in range(repeat):
        t0 = time.perf_counter()
        run(scale).block_until_ready()
        best = max(best, n * STEPS / (time.perf_counter() - t0))
    return best


_ARM = """
<mujoco>
  <option timestep="{dt}" integrator="RK4" gravity="0 0 0"/>
  <worldbody>
    <body name="link1">
      <joint name="q1" type="hinge" axis="0 0 1" damping="{visc}"/>
      <geom type="sphere" pos="{l1} 0 0" size="0.001" mass="{m1}"/>
      <body name="link2" pos="{l1} 0 0">
        <joint name="q2" type="hinge" axis="0 0 1" damping="{visc}"/>
        <geom type="sphere" pos="{l2} 0 0" size="0.001" mass="{m2}"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="q1"/>
    <motor joint="q2"/>
  </actuator>
</mujoco>
"""


def mujoco_rate(n: int, threads: int = 2, repeat: int = 1) -> float | None:
    """Trajectory-steps/s of MuJoCo + mjbatch on n rows on ``threads`` threads; best of ``repeat``.

    The masses sit at the link ends (the paper's point-mass arm); each row's masses and
    lengths are scaled (``expand`` of ``body_mass``, ``body_pos`` and ``body_ipos``, then
    ``set_const``). The
    law and the Coulomb friction are computed in numpy from the batch's states once per 1 ms
    step and written as the motors' controls; MuJoCo integrates the step with RK4.
    """
    try:
        import mjbatch
        import mujoco
        import numpy as np
    except ImportError:
        return None
    model = mujoco.MjModel.from_xml_string(_ARM.format(dt=DT, visc=VISC, l1=L1, l2=L2, m1=M1,
                                                       m2=M2))
    best = 0.0
    for _ in range(repeat):
        batch = mjbatch.Batch(model, n, threads)
        k = 1.0 + 0.1 * np.arange(n) / n
        mass = batch.expand("body_mass")
        mass[:] = mass * k[:, None]
        for name in ("body_pos", "body_ipos"):
            pos = batch.expand(name)
            pos[:] = pos * k[:, None, None]
        batch.set_const()
        qpos, qvel, ctrl = batch.bind("qpos"), batch.bind("qvel"), batch.bind("ctrl")
        batch.reset()
        qpos[:] = (0.3, 0.4)
        qvel[:] = 0.0
        t0 = time.perf_counter()
        for i in range(STEPS):
            t = i * DT
            e1, e2 = 0.3 + 0.1 * np.sin(t) - qpos[:, 0], 0.3 + 0.1 * np.cos(t) - qpos[:, 1]
            de1, de2 = 0.1 * np.cos(t) - qvel[:, 0], -0.1 * np.sin(t) - qvel[:, 1]
            ctrl[:, 0] = (KP * e1 + H * np.clip((de1 + C * e1) / PHI, -1, 1)
                          - COUL * np.sign(qvel[:, 0]))
            ctrl[:, 1] = (KP * e2 + H * np.clip((de2 + C * e2) / PHI, -1, 1)
                          - COUL * np.sign(qvel[:, 1]))
            batch.step()
        best = max(best, n * STEPS / (time.perf_counter() - t0))
    return best


def scipy_rate(n: int = 3) -> float:
    """Equivalent 1 ms steps/s of scipy solve_ivp (RK45, rtol = atol = 1e-6) on n rows."""
    from ptsmc.problem.dataset import load_dataset
    from ptsmc.simulation.rows import Row
    from ptsmc.simulation.simulate import simulate_reference

    ds = load_dataset()
    rows = [Row(ds.plant.perturbed(1 + 0.1 * j / n, 1 + 0.1 * j / n), ds.controllers["proposed"],
                ds.scenarios["nominal"]) for j in range(n)]
    t0 = time.perf_counter()
    for r in rows:
        sol = simulate_reference(r, rtol=1e-6, atol=1e-6, method="RK45")
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return n * STEPS / (time.perf_counter() - t0)


def versions() -> str:
    """The peers' versions, one phrase."""
    from importlib.metadata import PackageNotFoundError, version

    out = []
    for name in ("jax", "mujoco", "mjbatch", "scipy"):
        try:
            out.append(f"{name} {version(name)}")
        except PackageNotFoundError:
            out.append(f"{name} not installed")
    return ", ".join(out)
