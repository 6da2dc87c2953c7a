"""Monte Carlo on a Dask LocalCluster against the threaded single-process run, in one run.

Usage::

    python benchmarks/bench_dask.py [--samples 2000] [--workers 2] [--memory]

Prints, for the four compared controllers in the noise scenario (5 s at dt = 1 ms), the wall
time and throughput (trajectory-steps per second) of

* the single-process run (``monte_carlo_csv`` with the compiled kernel's ``--workers`` threads),
* the same run on a LocalCluster of ``--workers`` single-threaded processes, with the planned
  chunk size and with small chunks (50 samples),

and from the two Dask runs the overhead per chunk (scheduling, serialisation, the ordered
stream). With ``--memory`` it also streams 10^6 samples x 1 controller x 50 ms through the
LocalCluster and prints the client's peak traced memory and maximum resident set size: the
client holds a bounded window of chunks, not the run.

Wall-clock numbers depend on what else runs on the machine: run it on an idle one. The table goes
to the ``bench_dask.py`` section of ``benchmarks/RESULTS.md`` (``--no-write``: printed only).
"""

from __future__ import annotations

import argparse
import resource
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

from results import Section, add_write_option

from ptsmc.analysis.robustness import distributed as dist
from ptsmc.analysis.robustness.montecarlo import monte_carlo_csv
from ptsmc.problem.dataset import load_dataset


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=2000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--memory", action="store_true", help="also the 10^6-sample client memory")
    add_write_option(ap)
    a = ap.parse_args()
    sec = Section("bench_dask.py", "Monte Carlo on a Dask LocalCluster against the threaded run",
                  sys.argv[1:])
    import distributed

    n, w = a.samples, a.workers
    steps = n * 4 * 5000
    out = Path(tempfile.mkdtemp()) / "mc.csv"
    kw = dict(seed=1, data=load_dataset(), scenario="noise", progress=False)
    monte_carlo_csv(out, 2, **kw)  # compile or load the kernel here
    t_local = timed(lambda: monte_carlo_csv(out, n, workers=w, **kw))
    local_bytes = out.read_bytes()
    cluster = distributed.LocalCluster(n_workers=w, threads_per_worker=1, processes=True,
                                       dashboard_address=":0")
    client = distributed.Client(cluster)
    try:
        monte_carlo_csv(out, 2, client=client, **kw)  # workers load the kernel
        planned = dist.plan_chunks(n, dist.n_workers_of(client))
        t_plan = timed(lambda: monte_carlo_csv(out, n, client=client, **kw))
        same = out.read_bytes() == local_bytes
        small = 50
        t_small = timed(lambda: monte_carlo_csv(out, n, client=client, chunk=small, **kw))
        same = same and out.read_bytes() == local_bytes
        k_plan, k_small = len(planned), len(dist.plan_chunks(n, 1, small))
        per_chunk = (t_small - t_plan) / max(1, k_small - k_plan)
        print(f"{n} samples x 4 controllers x 5 s (noise), {w} workers; files identical: {same}")
        print(f"  single process, {w} kernel threads : {t_local:7.2f} s  "
              f"{steps / t_local:9.3g} trajectory-steps/s")
        print(f"  LocalCluster, {k_plan:4d} planned chunks : {t_plan:7.2f} s  "
              f"{steps / t_plan:9.3g} trajectory-steps/s  ({t_local / t_plan:.2f}x single process)")
        print(f"  LocalCluster, {k_small:4d} chunks of {small:3d}  : {t_small:7.2f} s  "
              f"{steps / t_small:9.3g} trajectory-steps/s  ({t_local / t_small:.2f}x single process)")
        print(f"  overhead per chunk: {per_chunk * 1e3:.1f} ms")
        body = [[f"single process, {w} kernel threads", f"{t_local:.2f}", f"{steps / t_local:.3g}", "1.00x"],
                [f"LocalCluster, {w} workers, {k_plan} planned chunks", f"{t_plan:.2f}",
                 f"{steps / t_plan:.3g}", f"{t_local / t_plan:.2f}x"],
                [f"LocalCluster, {w} workers, {k_small} chunks of {small}", f"{t_small:.2f}",
                 f"{steps / t_small:.3g}", f"{t_local / t_small:.2f}x"]]
        sec.table(["run", "wall [s]", "trajectory-steps/s", "x single process"], body,
                  caption=f"{n:,} samples x 4 controllers x 5 s (noise scenario); the files are "
                          f"{'byte-identical' if same else 'NOT identical'}; overhead per chunk "
                          f"{per_chunk * 1e3:.1f} ms.")
        if a.memory:
            m = 10**6
            tracemalloc.start()
            t = timed(lambda: monte_carlo_csv(out, m, seed=1, data=kw["data"], scenario="nominal",
                                              controllers="proposed", duration=0.05,
                                              client=client, progress=False))
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
            rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
            print(f"  10^6 samples x 1 controller x 50 ms streamed in {t:.1f} s: client peak "
                  f"traced memory {peak / 2**20:.1f} MiB, max RSS {rss:.0f} MiB, "
                  f"file {out.stat().st_size / 2**20:.0f} MiB")
            sec.text(f"10^6 samples x 1 controller x 50 ms streamed through the LocalCluster in {t:.1f} s: "
                     f"client peak traced memory {peak / 2**20:.1f} MiB, max RSS {rss:.0f} MiB.")
    finally:
        client.close()
        cluster.close()
    sec.write(a.write)


if __name__ == "__main__":
    main()
