r"""Monte Carlo chunks on a Dask cluster, streamed to the output in sample order.

A Monte Carlo chunk is a pure function of ``(seed, start, stop)`` and its settings
(:func:`ptsmc.analysis.robustness.montecarlo.run_chunk`), so running the chunks on Dask workers and writing
them in ``start`` order gives the same file, byte for byte, as the single-machine run. ptsmc
ships no cluster code: :mod:`dask.distributed` schedules the chunks, retries the chunks of a
worker that dies, and this module only

* plans the chunks from the sample count and the number of workers (:func:`plan_chunks`),
* connects to the scheduler within one time bound, the Dask handshake included, and refuses
  before any work an address where nothing answers, or where something that is not a Dask
  scheduler answers (:func:`connect`),
* keeps a bounded window of chunks in flight and yields their results in order
  (:func:`ordered_results`), so the client holds at most ``window`` chunk results, never the
  whole run.

Dask is imported only when a scheduler is asked for: ``import ptsmc`` and every run without
``scheduler=`` leave it out of ``sys.modules``.

Running on Dask threads is not faster than the compiled kernel's own threads on one machine (the
chunks are the same work, plus serialisation); the point is more machines. The benchmark
``benchmarks/bench_dask.py`` measures the overhead per chunk.
"""

from __future__ import annotations

import collections
import contextlib
import logging
import math
import os
import signal
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from ptsmc._util.validate import integer
from ptsmc.errors import InputError, PtsmcError

__all__ = [
    "LOCAL",
    "SchedulerError",
    "plan_chunks",
    "connect",
    "ordered_results",
    "map_ordered",
    "simulate_rows",
]

#: the ``scheduler`` value that starts a LocalCluster on this machine
LOCAL = "local"
#: bounds of the planned chunk size [samples]: small enough to spread 10^7 samples over many
#: tasks, large enough that the per-task overhead (tens of ms) stays below 1 % of the work
MIN_CHUNK = 200
MAX_CHUNK = 20_000
#: chunks per worker the planner aims at (load balance against per-chunk overhead)
CHUNKS_PER_WORKER = 4
#: seconds to wait for a scheduler before giving up
CONNECT_TIMEOUT = 10.0


class SchedulerError(PtsmcError, ConnectionError):
    """The Dask scheduler cannot be reached, or the run on it failed."""


def plan_chunks(samples: int, n_workers: int, chunk: int | None = None) -> list[tuple[int, int]]:
    """Split ``range(samples)`` into consecutive ``(start, stop)`` chunks.

    Parameters
    ----------
    samples : int
        Number of samples, >= 1.
    n_workers : int
        Number of workers (processes x threads) that will run the chunks, >= 1.
    chunk : int, optional
        Samples per chunk, >= 1. Default: about ``CHUNKS_PER_WORKER`` chunks per worker, kept
        within ``[MIN_CHUNK, MAX_CHUNK]`` (and never more than ``samples``).

    Returns
    -------
    list of (int, int)
        Consecutive half-open ranges covering ``0 .. samples``; all of one size but the last.

    Raises
    ------
    InputTypeError
        ``samples``, ``n_workers`` or ``chunk`` is not an integer (a float, a bool).
    InputError
        ``samples``, ``n_workers`` or ``chunk`` is < 1.
    """
    samples = _positive_int(samples, "samples")
    n_workers = _positive_int(n_workers, "n_workers")
    if chunk is None:
        chunk = math.ceil(samples / (CHUNKS_PER_WORKER * n_workers))
        chunk = min(samples, max(MIN_CHUNK, min(MAX_CHUNK, chunk)))
    else:
        chunk = _positive_int(chunk, "chunk")
    return [(a, min(samples, a + chunk)) for a in range(0, samples, chunk)]


def _positive_int(value, name: str) -> int:
    return integer(value, name, 1)


@contextlib.contextmanager
def connect(scheduler: str, n_workers: int | None = None,
            timeout: float = CONNECT_TIMEOUT) -> Iterator[Any]:
    """Yield a :class:`distributed.Client` for ``scheduler``; closed (and a local cluster stopped) on exit.

    Parameters
    ----------
    scheduler : str
        ``"local"``: start a :class:`distributed.LocalCluster` of ``n_workers`` single-threaded
        worker processes on this machine. Anything else: the address of a running scheduler
        (``tcp://host:8786`` or ``host:8786``).
    n_workers : int, optional
        Worker processes of the local cluster, >= 1 (default: the number of cores). Ignored for
        a remote scheduler, whose workers are whatever joined it.
    timeout : float
        Seconds to wait for the scheduler (and for its first worker), > 0.

    Yields
    ------
    distributed.Client

    Raises
    ------
    InputError
        ``scheduler`` is not a non-empty string, or ``n_workers`` is not an integer >= 1.
    SchedulerError
        Raised before any work is submitted, within about ``timeout`` seconds whatever listens
        at the address: nothing answers (no listener, or a listener that never replies), what
        answers is not a Dask scheduler (an HTTP server or proxy, a Dask worker), or the
        scheduler has no workers. The message names the address.

    Notes
    -----
    The whole connection is bounded: Dask's ``Client(timeout=)`` bounds the TCP connect but not
    its handshake (``distributed.comm.core.connect`` reads the peer's reply without a time
    limit; a silent listener keeps it waiting for good, an HTTP reply is read as a frame length
    of exabytes). Here the client's start is run with ``distributed.utils.sync``'s
    ``callback_timeout``, which cancels the start, handshake included, at the deadline.

    A local cluster's worker processes are started with SIGINT blocked, so that Ctrl-C in a
    terminal (sent to the whole process group) reaches this process alone, which stops the
    cluster. Its workers log critical errors only (``silence_logs``): not the warnings of
    cancelled tasks, nor the error a worker logs when its heartbeat finds the scheduler already
    gone, as it may when the cluster stops on Ctrl-C. A task's failure still reaches the client,
    as its exception.
    """
    if not isinstance(scheduler, str) or not scheduler.strip():
        raise InputError(f"scheduler must be 'local' or a scheduler address such as "
                         f"tcp://host:8786, got {scheduler!r}")
    if n_workers is not None:
        n_workers = _positive_int(n_workers, "n_workers")
    if isinstance(timeout, bool) or not isinstance(timeout, int | float) or not timeout > 0 \
            or not math.isfinite(timeout):
        raise InputError(f"timeout must be a finite number of seconds > 0, got {timeout!r}")
    deadline = time.monotonic() + timeout
    cluster = None
    try:
        if scheduler == LOCAL:
            cluster = _local_cluster(n_workers or os.cpu_count() or 1)
            client = _bounded_client(cluster, scheduler, timeout)
        else:
            client = _bounded_client(scheduler, scheduler, timeout)
        try:
            _wait_for_a_worker(client, scheduler, max(0.1, deadline - time.monotonic()))
            yield client
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()


def _local_cluster(n_workers: int):
    """Start a LocalCluster of single-threaded worker processes that ignore a terminal's Ctrl-C.

    Threads and processes inherit the signal mask of the thread that creates them: with SIGINT
    blocked while the cluster starts, its loop thread, and every worker process that thread
    spawns, keep it blocked. A SIGINT arriving meanwhile stays pending and is delivered to this
    thread when it is unblocked, as ``KeyboardInterrupt``. multiprocessing's resource tracker,
    started by the first process spawned, unblocks SIGINT in the thread that starts it; it is
    started here first, so that the loop thread's mask stays as set.
    """
    from multiprocessing import resource_tracker

    from distributed import LocalCluster  # only here: no Dask without a scheduler

    mask = hasattr(signal, "pthread_sigmask")
    if mask:
        resource_tracker.ensure_running()
        old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                            dashboard_address=":0", silence_logs=logging.CRITICAL)
    finally:
        if mask:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _bounded_client(address, scheduler: str, timeout: float):
    """``distributed.Client(address)`` whose whole start, handshake included, takes <= ``timeout``.

    Anything but a Dask scheduler answering in time is a :class:`SchedulerError` naming
    ``scheduler``.
    """
    from distributed import Client  # only here: no Dask without a scheduler

    class _Client(Client):
        def start(self, **kwargs):  # Client.__init__ calls it; sync() bounds the whole start
            try:
                super().start(callback_timeout=timeout, **kwargs)
            except BaseException:
                with contextlib.suppress(Exception):
                    self.close(timeout=1)
                raise

    try:
        return _Client(address, timeout=timeout, set_as_default=False)
    except TimeoutError:  # asyncio's and distributed's timeouts are TimeoutError
        raise SchedulerError(f"cannot reach a Dask scheduler at {scheduler!r} within {timeout:g} s "
                             f"(no Dask handshake: nothing listens there, or a server that is not "
                             f"a Dask scheduler)") from None
    except OSError as exc:  # refused, unreachable, closed by the peer
        raise SchedulerError(f"cannot reach a Dask scheduler at {scheduler!r} within {timeout:g} s "
                             f"({_first_line(exc)})") from None
    except MemoryError as exc:  # a non-Dask reply read as a frame length (exabytes)
        raise SchedulerError(f"{scheduler!r} answered, but not as a Dask scheduler (its reply "
                             f"announced an impossible message size: {_first_line(exc)})") \
            from None
    except Exception as exc:  # an answer that is not Dask's: an HTTP reply, a proxy, a worker
        raise SchedulerError(f"{scheduler!r} answered, but not as a Dask scheduler (the handshake "
                             f"failed: {type(exc).__name__}: {_first_line(exc)})") from None


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0][:200] if text else type(exc).__name__


def _wait_for_a_worker(client, scheduler: str, timeout: float) -> None:
    """Return when the cluster has a worker; SchedulerError after ``timeout`` seconds."""
    try:
        if not client.scheduler_info(n_workers=-1).get("workers"):
            client.wait_for_workers(1, timeout=timeout)
    except (OSError, TimeoutError) as exc:
        raise SchedulerError(f"the Dask scheduler at {scheduler!r} has no workers "
                             f"({type(exc).__name__}); start some with "
                             f"`dask worker {scheduler} --nthreads 1`") from None


def n_workers_of(client) -> int:
    """Total worker threads of a connected client (the parallelism the chunks can use)."""
    info = client.scheduler_info(n_workers=-1)["workers"]
    return max(1, sum(int(w.get("nthreads", 1)) for w in info.values()))


def ordered_results(client, fn: Callable, ranges: Sequence[tuple[int, int]], *,
                    args: tuple = (), window: int | None = None, key: str = "ptsmc-chunk",
                    on_done: Callable[[int, int], None] | None = None) -> Iterator[Any]:
    """Run ``fn(start, stop)`` for every range on the cluster; yield the results in range order.

    At most ``window`` chunks are submitted and not yet yielded at any time, so the client
    holds at most ``window`` results (the stream's memory does not grow with the run). A chunk
    that is lost with a dying worker is recomputed by Dask (``fn`` is pure, so the retry gives
    the same bytes).

    Parameters
    ----------
    client : distributed.Client
    fn : callable ``(start: int, stop: int, *args) -> result``
        A picklable pure function of the range.
    ranges : sequence of (int, int)
        From :func:`plan_chunks`.
    args : tuple
        Further arguments of every call; Dask futures among them (``client.scatter``) are
        resolved on the worker, so large inputs travel once, not with every chunk.
    window : int, optional
        Chunks in flight, >= 1 (default twice the cluster's worker threads, at least 2).
    key : str
        Prefix of the Dask task keys (one per range: ``f"{key}-{run token}-{start}-{stop}"``,
        the token unique to this call).
    on_done : callable ``(start, stop) -> None``, optional
        Called as each chunk *completes* (any order): drives a progress bar.

    Yields
    ------
    object
        ``fn(start, stop)`` for the ranges in order.

    Raises
    ------
    SchedulerError
        A chunk failed on the cluster for a reason other than a lost worker (its error is
        named), or the connection was lost.
    """
    from distributed import as_completed

    ranges = list(ranges)
    token = uuid.uuid4().hex[:12]  # two runs on one cluster never share a task key
    if window is None:
        window = 2 * n_workers_of(client)
    window = max(1, _positive_int(window, "window"))
    futures: dict[int, Any] = {}
    index_of: dict[str, int] = {}
    ready: collections.OrderedDict[int, Any] = collections.OrderedDict()
    nxt_submit = 0
    nxt_yield = 0
    pending = as_completed(loop=client.loop)  # this client's, not a process-wide default

    def submit_more():
        nonlocal nxt_submit
        while nxt_submit < len(ranges) and nxt_submit - nxt_yield < window:
            a, b = ranges[nxt_submit]
            fut = client.submit(fn, a, b, *args, key=f"{key}-{token}-{a}-{b}", pure=False)
            index_of[fut.key] = nxt_submit
            futures[nxt_submit] = fut
            pending.add(fut)
            nxt_submit += 1

    try:
        submit_more()
        while nxt_yield < len(ranges):
            while nxt_yield not in ready:
                fut = next(pending)
                i = index_of.pop(fut.key)
                try:
                    ready[i] = fut.result()
                except Exception as exc:  # the task itself raised (not a lost worker)
                    if isinstance(exc, PtsmcError):
                        raise
                    a, b = ranges[i]
                    raise SchedulerError(f"chunk {a}..{b} failed on the cluster: "
                                         f"{type(exc).__name__}: {exc}") from exc
                if on_done is not None:
                    on_done(*ranges[i])
            yield ready.pop(nxt_yield)
            futures.pop(nxt_yield).release()
            nxt_yield += 1
            submit_more()
    finally:
        for fut in futures.values():
            with contextlib.suppress(Exception):  # the client may be gone already
                fut.cancel()


def map_ordered(fn: Callable, ranges: Sequence[tuple[int, int]], *, scheduler: str | None = None,
                client=None, n_workers: int | None = None, timeout: float = CONNECT_TIMEOUT,
                key: str = "ptsmc-chunk",
                on_done: Callable[[int, int], None] | None = None) -> Iterator[Any]:
    """``fn(start, stop)`` over ``ranges`` in order: here, or on Dask when asked.

    Parameters
    ----------
    fn : callable ``(start, stop) -> result``
    ranges : sequence of (int, int)
    scheduler : str, optional
        None: run here, one chunk after the other (``fn`` uses the kernel's own threads).
        ``"local"`` or an address: on Dask (see :func:`connect`).
    client : distributed.Client, optional
        An already connected client (instead of ``scheduler``).
    n_workers : int, optional
        Local cluster size (``scheduler="local"``).
    timeout : float
        Seconds to wait for the scheduler (:func:`connect`).
    key, on_done
        As for :func:`ordered_results`.

    Yields
    ------
    object
        The results in range order.
    """
    if client is not None:
        yield from ordered_results(client, fn, ranges, key=key, on_done=on_done)
        return
    if scheduler is None:
        for a, b in ranges:
            out = fn(a, b)
            if on_done is not None:
                on_done(a, b)
            yield out
        return
    with connect(scheduler, n_workers, timeout) as cl:
        yield from ordered_results(cl, fn, ranges, key=key, on_done=on_done)


def simulate_rows(rows: Sequence, *, client=None, scheduler: str | None = None,
                  n_workers: int | None = None, chunk: int | None = None,
                  timeout: float = CONNECT_TIMEOUT, **simulate_kwargs):
    """Metrics of a batch of closed loops simulated on Dask in chunks of rows.

    Each row of :func:`ptsmc.simulation.simulate.simulate` is integrated independently, so
    simulating the rows in chunks on several workers gives the same metrics, bit for bit, as one
    call here. The rows travel to the cluster once (``client.scatter``).

    Parameters
    ----------
    rows : sequence of Row
        The closed loops.
    client : distributed.Client, optional
        A connected client; otherwise ``scheduler`` is connected (:func:`connect`).
    scheduler : str, optional
        ``"local"`` or a scheduler address (used when ``client`` is None).
    n_workers : int, optional
        Local cluster size (``scheduler="local"``).
    chunk : int, optional
        Rows per task (default planned from the rows and the workers, :func:`plan_chunks`).
    timeout : float
        Seconds to wait for the scheduler.
    **simulate_kwargs
        Passed to ``simulate`` (``dt``, ``duration``, ``seed``, ...); every task runs with
        ``record_every=0``, one thread, ``on_failure="nan"`` and no step check (check the step
        on the client first).

    Returns
    -------
    metrics : ndarray, shape (N, n_metrics, 2)
    failed : ndarray of bool, shape (N,)
    """
    import numpy as np

    rows = list(rows)
    with contextlib.ExitStack() as stack:
        if client is None:
            client = stack.enter_context(connect(scheduler, n_workers, timeout))
        ranges = plan_chunks(len(rows), n_workers_of(client), chunk)
        [shared] = client.scatter([rows])
        parts = list(ordered_results(client, _rows_task, ranges, args=(shared, simulate_kwargs),
                                     key="ptsmc-rows"))
    return np.concatenate([m for m, _ in parts]), np.concatenate([f for _, f in parts])


def _rows_task(start: int, stop: int, rows, kwargs):
    """One task of :func:`simulate_rows`: metrics and failures of ``rows[start:stop]``."""
    from ptsmc.simulation.simulate import simulate

    res = simulate(rows[start:stop], record_every=0, workers=1, on_failure="nan",
                   check_step=False, **kwargs)
    return res.metrics, res.failed
