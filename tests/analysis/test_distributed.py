"""ptsmc.analysis.robustness.distributed: Monte Carlo and gain sweeps on a Dask LocalCluster.

One 2-process LocalCluster is shared by the identity tests; the killed-worker test has its own.
Whatever answers at a scheduler address that is not a Dask scheduler (a silent listener, an HTTP
server, a proxy's reply, a peer that closes) is one line before any work, within the connect
timeout: the tests start those listeners themselves, on 127.0.0.1 only, and stop them at the end.
"""

import contextlib
import http.server
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from helpers import mentions

from ptsmc.analysis.robustness import distributed as dist
from ptsmc.analysis.robustness.montecarlo import monte_carlo, monte_carlo_csv, write_csv
from ptsmc.analysis.robustness.sweep import gain_sweep
from ptsmc.cli.main import main
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.dataset import load_dataset

distributed = pytest.importorskip("distributed")

DUR = 0.3  # [s] short runs: the file identity does not depend on the length
DATA = load_dataset()


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=":0")
    cl = distributed.Client(cluster)
    yield cl
    cl.close()
    cluster.close()


def _reference(tmp_path, name, samples, seed, scenario="noise", controllers="proposed,ctc,smc,pdsmc"):
    ref = monte_carlo(samples, seed=seed, data=DATA, scenario=scenario, controllers=controllers,
                      duration=DUR, progress=False)
    return write_csv(ref, tmp_path / name).read_bytes()


@pytest.mark.parametrize("seed, chunk", [(0, 3), (7, 5), (2016, None)],
                         ids=["seed0-chunk3", "seed7-chunk5", "seed2016-planned"])
def test_dask_file_is_byte_identical(client, tmp_path, seed, chunk):
    want = _reference(tmp_path, "ref.csv", 13, seed)
    out = tmp_path / "dask.csv"
    summary = monte_carlo_csv(out, 13, seed=seed, data=DATA, scenario="noise", duration=DUR, chunk=chunk,
                              client=client, progress=False)
    assert out.read_bytes() == want
    assert summary.rows == {c: 13 for c in ("proposed", "ctc", "smc", "pdsmc")}


def test_local_stream_equals_in_memory_writer(tmp_path):
    want = _reference(tmp_path, "ref.csv", 11, 5, scenario="disturbance")
    out = tmp_path / "stream.csv"
    monte_carlo_csv(out, 11, seed=5, data=DATA, scenario="disturbance", duration=DUR, chunk=4,
                    progress=False)
    assert out.read_bytes() == want


def test_gain_sweep_on_dask_equals_one_batch(client):
    kw = dict(kp_values=[0.0, 5.0, 20.0], h_values=[30.0, 55.0], phi_values=[0.05, 0.2], data=DATA,
              scenario="noise", duration=DUR, seed=3)
    here = gain_sweep(**kw)
    there = gain_sweep(**kw, client=client, chunk=5)
    assert np.array_equal(here.metrics, there.metrics, equal_nan=True)
    assert np.array_equal(here.failed, there.failed) and here.dt == there.dt


def test_ordered_results_bounds_the_window(client):
    """At most ``window`` chunks are in flight: results come back in order, none held early."""
    ranges = dist.plan_chunks(20, 1, 2)
    seen = []
    out = list(dist.ordered_results(client, _identity, ranges, window=3,
                                    on_done=lambda a, b: seen.append(a)))
    assert out == [(a, b) for a, b in ranges]
    assert sorted(seen) == [a for a, _ in ranges]


def _identity(a, b):
    return (a, b)


def test_killed_worker_costs_only_a_retry(tmp_path):
    want = _reference(tmp_path, "ref.csv", 120, 9, controllers="proposed,ctc")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=":0")
    cl = distributed.Client(cluster)
    try:
        pids = cl.run(os.getpid)
        out = tmp_path / "killed.csv"
        errors = []

        def run():
            try:
                monte_carlo_csv(out, 120, seed=9, data=DATA, scenario="noise", controllers="proposed,ctc",
                                duration=DUR, chunk=6, client=cl, progress=False)
            except Exception as exc:  # reported below
                errors.append(exc)

        th = threading.Thread(target=run)
        th.start()
        victim = None
        deadline = time.monotonic() + 60
        while victim is None and time.monotonic() < deadline and th.is_alive():
            busy = [w for w, tasks in cl.processing().items() if tasks]
            if busy:
                victim = busy[0]
            else:
                time.sleep(0.005)
        assert victim is not None, "no chunk was ever seen running"
        os.kill(pids[victim], signal.SIGKILL)  # a worker dies with a chunk in hand
        th.join(120)
        assert not th.is_alive() and not errors, errors
        assert out.read_bytes() == want
        assert victim not in cl.scheduler_info(n_workers=-1)["workers"]
    finally:
        cl.close()
        cluster.close()


def test_unreachable_scheduler_is_one_line_before_any_work(tmp_path, capsys):
    out = tmp_path / "x.csv"
    t0 = time.monotonic()
    status = main(["montecarlo", "--samples", "5", "--seed", "0", "--quiet", "--csv", str(out),
                   "--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "0.25"])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert len(err) == 1 and err[0].startswith(
        "ptsmc: error: cannot reach a Dask scheduler at 'tcp://127.0.0.1:9' within 0.25 s"), err
    assert not out.exists() and time.monotonic() - t0 < 30


@pytest.mark.parametrize("args, fragment", [
    (["--scheduler", ""], "scheduler must be 'local' or a scheduler address"),
    (["--scheduler", "local", "--connect-timeout", "0"], "timeout must be a finite number"),
    (["--scheduler", "local", "--workers", "0"], "workers must be an integer in 1.."),
], ids=["empty", "timeout", "workers"])
def test_bad_scheduler_options(tmp_path, capsys, args, fragment):
    assert main(["montecarlo", "--samples", "2", "--seed", "0", "--quiet",
                 "--csv", str(tmp_path / "x.csv"), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0], err


def test_plan_chunks():
    assert dist.plan_chunks(10, 4, 3) == [(0, 3), (3, 6), (6, 9), (9, 10)]
    r = dist.plan_chunks(10**7, 8)
    assert r[0] == (0, dist.MAX_CHUNK) and r[-1][1] == 10**7  # large runs: capped chunks
    assert dist.plan_chunks(50, 2) == [(0, 50)]  # small runs: one chunk (MIN_CHUNK)
    sizes = {b - a for a, b in dist.plan_chunks(40_000, 2)}
    assert sizes == {5000}  # CHUNKS_PER_WORKER chunks per worker
    with pytest.raises(InputError, match=mentions("samples", "integer >= 1", "0")):
        dist.plan_chunks(0, 1)
    with pytest.raises(InputTypeError, match=mentions("chunk", "integer >= 1", "1.5")):
        dist.plan_chunks(5, 1, 1.5)
    with pytest.raises(InputTypeError, match=mentions("n_workers", "integer >= 1", "True")):
        dist.plan_chunks(5, True)


def test_robustness_map_on_dask_equals_one_batch(client):
    from ptsmc.analysis.robustness.map import robustness_map

    law = DATA.controllers["proposed"]
    sc = DATA.scenarios["noise"]
    kw = dict(kp_values=[0.0, 5.0, 10.0], h_values=[40.0, 55.0], phi=law.phi, c=law.c,
              streams=2, seed=4)
    here = robustness_map(DATA.plant, sc, **kw)
    there = robustness_map(DATA.plant, sc, **kw, client=client, chunk=5)
    assert np.array_equal(here.metrics, there.metrics, equal_nan=True)
    assert np.array_equal(here.failed, there.failed) and here.dt == there.dt


# ---- whatever answers at the address: bounded, one line, naming it -------------------------


@contextlib.contextmanager
def _listener(kind: str):
    """Yield the address of a listener on 127.0.0.1 that is not a Dask scheduler.

    ``silent`` accepts and never replies; ``proxy`` replies an HTTP 400 at once (as a proxy in
    the way does); ``close`` accepts and closes; ``http`` is Python's HTTP server. One thread,
    stopped (and every socket closed) when the block ends.
    """
    if kind == "http":
        server = http.server.ThreadingHTTPServer(("127.0.0.1", 0),
                                                 http.server.BaseHTTPRequestHandler)
        th = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05},
                              daemon=True)
        th.start()
        try:
            yield f"tcp://127.0.0.1:{server.server_address[1]}"
        finally:
            server.shutdown()
            server.server_close()
            th.join(10)
        return
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(16)
    sock.settimeout(0.05)
    stop, held = threading.Event(), []

    def serve():
        while not stop.is_set() and len(held) < 64:   # bounded: a few connections per test
            try:
                conn, _ = sock.accept()
            except OSError:
                continue
            if kind == "proxy":
                conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
            if kind == "close":
                conn.close()
            else:
                held.append(conn)

    th = threading.Thread(target=serve, daemon=True)
    th.start()
    try:
        yield f"tcp://127.0.0.1:{sock.getsockname()[1]}"
    finally:
        stop.set()
        th.join(10)
        for conn in held:
            conn.close()
        sock.close()


KINDS = ["silent", "http", "proxy", "close"]


@pytest.mark.parametrize("kind", KINDS)
def test_a_listener_that_is_no_dask_scheduler_is_one_line_within_the_timeout(tmp_path, kind):
    """A silent listener or an HTTP server does not hang the command (Dask bounds the TCP connect,
    not its handshake: the command bounds the handshake too), and a proxy's reply is not read as a
    message size (which Dask answers with 'out of memory (Unable to allocate 3.07 EiB)'). The
    subprocess is bounded by its own timeout."""
    out = tmp_path / "x.csv"
    with _listener(kind) as address:
        proc = subprocess.run([sys.executable, "-m", "ptsmc", "montecarlo", "--samples", "4",
                               "--seed", "0", "--quiet", "--scheduler", address,
                               "--connect-timeout", "1", "--csv", str(out)],
                              capture_output=True, text=True, timeout=90)
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    err = proc.stderr.splitlines()
    assert len(err) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert err[0].startswith("ptsmc: error: "), err
    assert f"{address!r}" in err[0] and "Dask scheduler" in err[0], err
    assert "out of memory" not in err[0]
    assert not out.exists() and [p.name for p in tmp_path.iterdir()] == []


@pytest.mark.parametrize("kind, match", [
    ("silent", r"cannot reach a Dask scheduler at '.*' within 1 s \(no Dask handshake"),
    ("http", r"cannot reach a Dask scheduler at '.*' within 1 s \(no Dask handshake"),
    ("proxy", r"answered, but not as a Dask scheduler \(its reply announced an impossible "
              r"message size"),
    ("close", r"cannot reach a Dask scheduler at '.*' within 1 s"),
], ids=KINDS)
def test_connect_refuses_what_is_not_a_dask_scheduler(kind, match):
    """In a thread this test waits for at most 60 s: a connect that hangs fails, not the suite."""
    outcome = []

    def attempt(address):
        try:
            with dist.connect(address, timeout=1.0):
                outcome.append(None)
        except BaseException as exc:  # reported below
            outcome.append(exc)

    with _listener(kind) as address:
        th = threading.Thread(target=attempt, args=(address,), daemon=True)
        th.start()
        th.join(60)
        assert not th.is_alive(), f"connect({address!r}, timeout=1.0) still waiting after 60 s"
    (exc,) = outcome
    assert isinstance(exc, dist.SchedulerError), repr(exc)
    assert re.search(match, str(exc)) and address in str(exc), str(exc)


def test_a_real_scheduler_address_still_connects(client, tmp_path):
    """The bounded start changes nothing for a Dask scheduler: the same file, byte for byte."""
    want = _reference(tmp_path, "ref.csv", 5, 3)
    out = tmp_path / "addr.csv"
    monte_carlo_csv(out, 5, seed=3, data=DATA, scenario="noise", duration=DUR,
                    scheduler=client.scheduler.address, connect_timeout=20.0, progress=False)
    assert out.read_bytes() == want


def test_ctrl_c_during_a_local_cluster_run_is_one_line_and_exit_130(tmp_path):
    """Ctrl-C in a terminal reaches the whole process group. The run is paused right after its
    first chunk arrived, the CSV's temporary file open and other chunks running on the workers
    (the PTSMC_FAULT_PAUSE hook), then the group gets SIGINT: exit 130, one line, no warning or
    traceback from the workers, no file left, no process of the group left."""
    from ptsmc._util.atomic import FAULT_ENV

    out = tmp_path / "mc.csv"
    env = {**os.environ, FAULT_ENV: "open@mc.csv"}
    proc = subprocess.Popen([sys.executable, "-m", "ptsmc", "montecarlo", "--samples", "2000",
                             "--seed", "0", "--controllers", "proposed", "--scheduler", "local",
                             "--workers", "2", "--quiet", "--csv", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True)
    try:
        first = proc.stderr.readline()
        assert first.startswith("ptsmc-fault: paused at open "), first
        os.killpg(proc.pid, signal.SIGINT)      # what a terminal's Ctrl-C does
        rest = proc.communicate(timeout=120)[1]
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(30)
    assert proc.returncode == 130, rest
    assert rest == "ptsmc: interrupted\n", rest
    assert [p.name for p in tmp_path.iterdir()] == []
    for _ in range(200):                          # the workers go down with the cluster
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.05)
    else:
        pytest.fail("worker processes outlived the interrupted run")
