"""ptsmc._util.atomic: atomic writes under faults (signals, full disk, concurrent writers), staged sets,
and the output-path refusals every command makes before it starts."""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from helpers import ROOT_DIR, mentions

from ptsmc._util import atomic as _io
from ptsmc._util.atomic import (
    FAULT_ENV,
    atomic_write,
    check_output_file,
    check_output_folder,
    check_outputs,
    staged_outputs,
    write_bytes_atomic,
    write_text_atomic,
)
from ptsmc.errors import DataError, InputError, InputTypeError, OutputError

OLD = "old content\n"
#: big enough that the writer's buffer is flushed many times: a torn file would show
NEW = "".join(f"line {i:06d} of the new content\n" for i in range(20000))


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


# --------------------------------------------------------------------------------------------
# atomic_write
# --------------------------------------------------------------------------------------------


def test_atomic_write_replaces_whole_file_and_keeps_its_mode(tmp_path):
    p = tmp_path / "out.txt"
    p.write_text(OLD)
    p.chmod(0o640)
    write_text_atomic(p, NEW)
    assert p.read_text() == NEW
    assert p.stat().st_mode & 0o777 == 0o640
    assert _leftovers(tmp_path) == []


def test_new_file_gets_the_umask_mode(tmp_path):
    old = os.umask(0o027)
    try:
        write_bytes_atomic(tmp_path / "b.bin", b"\x00\x01")
    finally:
        os.umask(old)
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"
    assert (tmp_path / "b.bin").stat().st_mode & 0o777 == 0o640


def test_symlinked_target_is_written_where_it_points_and_the_link_stays(tmp_path):
    real = tmp_path / "real" / "f.csv"
    real.parent.mkdir()
    real.write_text(OLD)
    link = tmp_path / "link.csv"
    link.symlink_to(real)
    write_text_atomic(link, NEW)
    assert link.is_symlink() and real.read_text() == NEW
    assert _leftovers(real.parent) == [] and _leftovers(tmp_path) == []


def test_exception_inside_the_block_keeps_the_old_file(tmp_path):
    p = tmp_path / "out.txt"
    p.write_text(OLD)
    with pytest.raises(KeyError), atomic_write(p) as fh:
        fh.write(NEW[:1000])
        raise KeyError("boom")
    assert p.read_text() == OLD and _leftovers(tmp_path) == []


def test_bad_arguments(tmp_path):
    with pytest.raises(InputError, match=mentions("mode", "'w' or 'wb'", "'a'")):
        with atomic_write(tmp_path / "x", "a"):
            pass
    with pytest.raises(InputTypeError, match=mentions("path", "str or path-like", "None")):
        with atomic_write(None):
            pass
    with pytest.raises(InputTypeError, match=mentions("text", "a str", "bytes")):
        write_text_atomic(tmp_path / "x", b"x")
    with pytest.raises(InputTypeError, match=mentions("data", "bytes", "str")):
        write_bytes_atomic(tmp_path / "x", "x")
    with pytest.raises(OutputError, match=r"missing/x\.txt: no such file or directory"):
        write_text_atomic(tmp_path / "missing" / "x.txt", "x")


def _dev_full(monkeypatch, tmp_path):
    """Make the next temporary file a descriptor on /dev/full: the kernel's own ENOSPC."""
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    real = _io.tempfile.mkstemp

    def mkstemp(*args, **kwargs):
        fd, name = real(*args, **kwargs)
        os.close(fd)
        return os.open("/dev/full", os.O_WRONLY), name

    monkeypatch.setattr(_io.tempfile, "mkstemp", mkstemp)


def test_full_disk_keeps_the_old_file_and_names_it(tmp_path, monkeypatch):
    p = tmp_path / "out.csv"
    p.write_text(OLD)
    _dev_full(monkeypatch, tmp_path)
    with pytest.raises(OutputError) as info:
        write_text_atomic(p, NEW)
    assert str(info.value) == f"{p}: no space left on device"
    assert p.read_text() == OLD and _leftovers(tmp_path) == []


@pytest.mark.parametrize("where", ["fsync", "replace"])
def test_failure_at_fsync_or_rename_keeps_the_old_file(tmp_path, monkeypatch, where):
    p = tmp_path / "out.csv"
    p.write_text(OLD)

    def fail(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(_io.os, where, fail)
    with pytest.raises(OutputError, match=r"out\.csv: no space left on device$"):
        write_text_atomic(p, NEW)
    monkeypatch.undo()
    assert p.read_text() == OLD and _leftovers(tmp_path) == []


def test_full_disk_on_the_command_line_is_one_line_exit_2(tmp_path, monkeypatch, capsys):
    from ptsmc.cli.main import main

    p = tmp_path / "run.csv"
    p.write_text(OLD)
    _dev_full(monkeypatch, tmp_path)
    assert main(["simulate", "--controller", "zero", "--scenario", "nominal", "--duration", "0.01",
                 "--csv", str(p)]) == 2
    assert capsys.readouterr().err == f"ptsmc: error: {p}: no space left on device\n"
    assert p.read_text() == OLD and _leftovers(tmp_path) == []


# --------------------------------------------------------------------------------------------
# Signals at every stage of a write, made deterministic by the PTSMC_FAULT_PAUSE hook
# --------------------------------------------------------------------------------------------

WRITER = """
import sys, types
pkg = types.ModuleType("ptsmc")  # import ptsmc._util.atomic alone: no numpy, a fast start
pkg.__path__ = [sys.argv[2]]
sys.modules["ptsmc"] = pkg
from ptsmc._util.atomic import atomic_write, raise_on_signals
text = sys.stdin.read()
with raise_on_signals(), atomic_write(sys.argv[1]) as fh:  # as the command line does
    for k in range(0, len(text), 4096):
        fh.write(text[k:k + 4096])
print("finished", flush=True)
"""


def _start_writer(path: Path, stage: str | None, text: str = NEW) -> subprocess.Popen:
    env = dict(os.environ)
    env.pop(FAULT_ENV, None)
    if stage:
        env[FAULT_ENV] = stage
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(path), str(_io.package_folder())],
                            stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    proc.stdin.write(text)
    proc.stdin.close()
    return proc


def _wait_paused(proc: subprocess.Popen, stage: str) -> None:
    line = proc.stderr.readline()
    assert line.startswith(f"ptsmc-fault: paused at {stage} "), line


# stage, signal, what the target must hold afterwards
CASES = [("open", signal.SIGINT, OLD), ("mid", signal.SIGTERM, OLD), ("mid", signal.SIGHUP, OLD),
         ("mid", signal.SIGKILL, OLD), ("written", signal.SIGINT, OLD),
         ("written", signal.SIGHUP, OLD), ("replace", signal.SIGTERM, OLD),
         ("done", signal.SIGINT, NEW)]


def test_signal_at_each_stage_leaves_old_or_complete_file(tmp_path):
    """Old before the rename, complete new after it, never torn; no temporary file is left
    unless the process was killed outright (SIGKILL), and even then the target is intact."""
    procs = []
    for k, (stage, _sig, _) in enumerate(CASES):  # started together: imports overlap
        p = tmp_path / f"case{k}" / "out.csv"
        p.parent.mkdir()
        p.write_text(OLD)
        procs.append((p, _start_writer(p, stage)))
    for (p, proc), (stage, sig, want) in zip(procs, CASES, strict=True):
        _wait_paused(proc, stage)
        if stage == "mid":  # the temporary file really holds part of the new content
            (tmp,) = [q for q in p.parent.iterdir() if q.name.endswith(".tmp")]
            assert 0 < tmp.stat().st_size < len(NEW)
        proc.send_signal(sig)
        proc.wait(timeout=30)
        assert p.read_text() == want, (stage, sig)
        if sig != signal.SIGKILL:
            assert _leftovers(p.parent) == [], (stage, sig)
        proc.stdout.close()
        proc.stderr.close()


@pytest.mark.parametrize("sig, status, line", [
    (signal.SIGTERM, 143, "ptsmc: terminated\n"),
    (signal.SIGHUP, 129, "ptsmc: hung up\n"),   # the terminal was closed
], ids=["SIGTERM", "SIGHUP"])
def test_a_signal_during_a_command_exits_128_plus_it_and_leaves_no_temp(tmp_path, sig, status,
                                                                         line):
    out = tmp_path / "run.csv"
    out.write_text(OLD)
    env = {**os.environ, FAULT_ENV: "mid@run.csv"}
    proc = subprocess.Popen([sys.executable, "-m", "ptsmc", "simulate", "--controller", "zero",
                             "--scenario", "nominal", "--duration", "0.5", "--csv", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    _wait_paused(proc, "mid")
    assert len(_leftovers(tmp_path)) == 1   # mid-write: the temporary file is there
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status
    assert err == line
    assert out.read_text() == OLD and _leftovers(tmp_path) == []


def test_two_writers_on_one_path_give_one_complete_file(tmp_path):
    """Writer A has its complete temporary file ready when writer B replaces the target; A's
    rename then wins: the result is A's whole content, never a mix."""
    p = tmp_path / "out.csv"
    p.write_text(OLD)
    a_text = NEW.replace("new", "AAA")
    b_text = NEW.replace("new", "BBB")
    a = _start_writer(p, "replace", a_text)
    _wait_paused(a, "replace")
    b = _start_writer(p, None, b_text)
    assert b.wait(timeout=30) == 0
    assert p.read_text() == b_text
    a.send_signal(signal.SIGUSR1)  # resume A
    assert a.wait(timeout=30) == 0
    assert p.read_text() == a_text and _leftovers(tmp_path) == []
    for proc in (a, b):
        proc.stdout.close()
        proc.stderr.close()


def test_concurrent_threads_never_show_a_torn_file(tmp_path):
    p = tmp_path / "out.csv"
    texts = [NEW.replace("new", f"w{k}") for k in range(3)]
    write_text_atomic(p, texts[0])
    seen, stop = set(), threading.Event()

    def writer(text):
        for _ in range(15):
            write_text_atomic(p, text)

    def reader():
        while not stop.is_set():
            seen.add(p.read_text())

    r = threading.Thread(target=reader)
    r.start()
    ws = [threading.Thread(target=writer, args=(t,)) for t in texts]
    for w in ws:
        w.start()
    for w in ws:
        w.join()
    stop.set()
    r.join()
    assert seen <= set(texts) and p.read_text() in texts and _leftovers(tmp_path) == []


# --------------------------------------------------------------------------------------------
# staged_outputs: a set of files, renamed only when all are written
# --------------------------------------------------------------------------------------------


def test_staged_set_is_renamed_only_at_the_end(tmp_path):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    a.write_text(OLD)
    with staged_outputs() as written:
        write_text_atomic(a, "new a\n")
        assert a.read_text() == OLD  # nothing visible yet
        write_text_atomic(b, "new b\n")
        assert not b.exists()
    assert written == [a, b]
    assert a.read_text() == "new a\n" and b.read_text() == "new b\n"
    assert _leftovers(tmp_path) == []


def test_staged_set_failing_part_way_changes_nothing(tmp_path):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    a.write_text(OLD)
    with pytest.raises(RuntimeError, match="step 2 failed"), staged_outputs():
        write_text_atomic(a, "new a\n")
        raise RuntimeError("step 2 failed")
    assert a.read_text() == OLD and not b.exists() and _leftovers(tmp_path) == []


def test_staged_rename_failure_says_which_files_were_replaced(tmp_path, monkeypatch):
    files = [tmp_path / f"{k}.txt" for k in range(3)]
    for f in files:
        f.write_text(OLD)
    real, calls = os.replace, []

    def replace(src, dst):
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(errno.EIO, os.strerror(errno.EIO))
        real(src, dst)

    monkeypatch.setattr(_io.os, "replace", replace)
    with pytest.raises(OutputError) as info, staged_outputs():
        for f in files:
            write_text_atomic(f, "new\n")
    assert str(info.value) == (f"{files[1]}: input/output error; replaced: {files[0]}; unchanged "
                               f"(previous content kept): {files[1]}, {files[2]}")
    assert [f.read_text() for f in files] == ["new\n", OLD, OLD]
    assert _leftovers(tmp_path) == []


# --------------------------------------------------------------------------------------------
# Output-path refusals
# --------------------------------------------------------------------------------------------


def test_output_file_refusals(tmp_path):
    d = tmp_path
    (d / "dir").mkdir()
    (d / "file").write_text("")
    (d / "ro.csv").write_text(OLD)
    (d / "ro.csv").chmod(0o444)
    (d / "rodir").mkdir()
    (d / "dangling").symlink_to(d / "nowhere")
    (d / "loop1").symlink_to(d / "loop2")
    (d / "loop2").symlink_to(d / "loop1")
    (d / "deaddir").symlink_to(d / "gone", target_is_directory=True)
    cases = [
        ("", "--csv must name a file, got ''"),
        ("a\0b", "--csv 'a\\x00b' contains a NUL byte"),
        (str(d / "dir"), f"--csv {str(d / 'dir')!r} is a folder; give a file name"),
        (str(d / "x") + "/", f"--csv {str(d / 'x') + '/'!r} is a folder; give a file name"),
        ("/dev/null", "--csv '/dev/null' is not a regular file (a device, pipe or socket)"),
        (str(d / "ro.csv"), f"--csv {str(d / 'ro.csv')!r} is read-only"),
        (str(d / "dangling"), f"--csv {str(d / 'dangling')!r} is a dangling symbolic link"),
        (str(d / "loop1"), f"--csv {str(d / 'loop1')!r} is a symbolic link loop"),
        (str(d / "missing" / "x.csv"),
         f"--csv {str(d / 'missing' / 'x.csv')!r}: folder {str(d / 'missing')!r} does not exist"),
        (str(d / "deaddir" / "x.csv"), f"folder {str(d / 'deaddir')!r} is a dangling symbolic link"),
        (str(d / "loop1" / "x.csv"), f"folder {str(d / 'loop1')!r} is a symbolic link loop"),
        (str(d / "file" / "x.csv"),
         f"--csv {str(d / 'file' / 'x.csv')!r}: {str(d / 'file')!r} is a file, not a folder"),
        (str(d / "file" / "deeper" / "x.csv"), f"{str(d / 'file')!r} is a file, not a folder"),
        ("-", "--csv '-'"),  # not standard output unless the command allows it
    ]
    (d / "rodir").chmod(0o555)
    try:
        cases.append((str(d / "rodir" / "x.csv"), f"folder {str(d / 'rodir')!r} is not writable"))
        for path, fragment in cases:
            with pytest.raises(OutputError) as info:
                check_output_file(path, "--csv")
            assert fragment in str(info.value), (path, str(info.value))
    finally:
        (d / "rodir").chmod(0o755)
    assert check_output_file("-", "--csv", stdout=True) is None
    assert check_output_file(d / "new.csv", "--csv") == d / "new.csv"
    assert check_output_file(d / "a" / "b" / "new.csv", "--csv", make_folders=True)


def test_output_folder_refusals(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(OutputError, match="--out must name a folder, got ''"):
        check_output_folder("", "--out")
    with pytest.raises(OutputError, match="exists and is not a folder"):
        check_output_folder(tmp_path / "file", "--out")
    assert check_output_folder(tmp_path / "new" / "sub", "--out") == tmp_path / "new" / "sub"


def test_output_resolving_to_an_input_is_refused(tmp_path):
    data = tmp_path / "plant.toml"
    data.write_text("[plant]\n")
    (tmp_path / "link.csv").symlink_to(data)
    os.link(data, tmp_path / "hard.csv")
    for name in ("plant.toml", "link.csv", "hard.csv"):
        with pytest.raises(OutputError) as info:
            check_outputs({"--csv": tmp_path / name}, inputs=[data])
        assert f"is the input file {str(data)!r}" in str(info.value)
        assert "an output must not overwrite an input" in str(info.value)
    assert data.read_text() == "[plant]\n"


def test_output_inside_the_package_is_refused(tmp_path):
    target = _io.package_folder() / "__init__.py"
    (tmp_path / "sneaky.py").symlink_to(target)
    for path in (target, tmp_path / "sneaky.py", _io.package_folder() / "new.csv"):
        with pytest.raises(OutputError, match="is inside the installed ptsmc package"):
            check_outputs({"--csv": path})
    with pytest.raises(OutputError, match="is inside the installed ptsmc package"):
        check_outputs(folders={"--out": _io.package_folder() / "out"})


def test_two_outputs_naming_one_file_are_refused(tmp_path):
    (tmp_path / "a.csv").write_text("")
    (tmp_path / "b.csv").symlink_to(tmp_path / "a.csv")
    with pytest.raises(OutputError, match=r"--json '.*b\.csv' and --csv '.*a\.csv' are the same"):
        check_outputs([("--csv", tmp_path / "a.csv"), ("--json", tmp_path / "b.csv")])
    with pytest.raises(OutputError, match="are the same file"):  # neither exists yet
        check_outputs([("--a", tmp_path / "n.csv"), ("--b", tmp_path / "." / "n.csv")])


# --------------------------------------------------------------------------------------------
# The commands: refusals before any work, --csv -
# --------------------------------------------------------------------------------------------

SIM = ["simulate", "--controller", "zero", "--scenario", "nominal", "--duration", "0.01"]


def _one_line(err: str, fragment: str) -> None:
    assert err.startswith("ptsmc: error: ") and err.count("\n") == 1, err
    assert fragment in err, err


def test_simulate_refuses_a_data_file_and_a_package_file(tmp_path, capsys):
    from ptsmc.cli.main import main
    from ptsmc.problem.dataset import packaged_data_folder

    plant = packaged_data_folder() / "plant.toml"
    before = plant.read_bytes()
    (tmp_path / "p.csv").symlink_to(plant)
    for out, fragment in [(plant, "is the input file"), (tmp_path / "p.csv", "is the input file"),
                          (_io.package_folder() / "x.csv", "inside the installed ptsmc package")]:
        assert main(SIM + ["--csv", str(out)]) == 2
        cap = capsys.readouterr()
        assert cap.out == ""
        _one_line(cap.err, fragment)
    assert plant.read_bytes() == before


def test_simulate_csv_dash_writes_standard_output(capsys):
    from ptsmc.cli.main import main

    assert main(SIM + ["--csv", "-"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "t,q1,q2,dq1,dq2,qd1,qd2,e1,e2,tau1,tau2"
    assert len(lines) == 1 + 11  # 0.01 s at 1 ms, both ends
    assert lines[1].split(",")[:3] == ["0", "0.3", "0.4"]


def test_reproduce_checks_every_output_before_any_work(tmp_path, capsys):
    from ptsmc.cli.main import main

    (tmp_path / "figures" / "fig02_uncertainty_link1.png").mkdir(parents=True)
    assert main(["reproduce", "--out", str(tmp_path)]) == 2
    cap = capsys.readouterr()
    assert cap.out == ""  # nothing simulated
    _one_line(cap.err, "fig02_uncertainty_link1.png' is a folder; give a file name")
    assert not (tmp_path / "data").exists()


def test_reproduce_refuses_an_output_linked_to_an_input(tmp_path, capsys):
    from ptsmc.cli.main import main
    from ptsmc.problem.dataset import packaged_data_folder

    gains = packaged_data_folder() / "gains.toml"
    (tmp_path / "data" / "results").mkdir(parents=True)
    (tmp_path / "data" / "results" / "claims.txt").symlink_to(gains)
    assert main(["reproduce", "--out", str(tmp_path)]) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    _one_line(cap.err, f"is the input file {str(gains)!r}")


def test_an_edited_data_folder_is_protected_too(tmp_path, capsys):
    from ptsmc.cli.main import main
    from ptsmc.problem.dataset import DATA_FILES, packaged_data_folder

    data = tmp_path / "mydata"
    data.mkdir()
    for f in DATA_FILES:
        (data / f).write_text((packaged_data_folder() / f).read_text())
    before = (data / "scenarios.toml").read_text()
    assert main(SIM + ["--data", str(data), "--csv", str(data / "scenarios.toml")]) == 2
    _one_line(capsys.readouterr().err, f"is the input file {str(data / 'scenarios.toml')!r}")
    assert (data / "scenarios.toml").read_text() == before


def test_student_edition_refuses_to_overwrite_a_source_notebook_through_a_link(tmp_path, capsys):
    import nbformat

    from ptsmc.cli.main import main

    src, out = tmp_path / "src", tmp_path / "out"
    src.mkdir()
    out.mkdir()
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("x = 1")])
    nbformat.write(nb, src / "a.ipynb")
    before = (src / "a.ipynb").read_text()
    (out / "student").mkdir()  # the student edition goes to out/student/ (otter's layout)
    (out / "student" / "a.ipynb").symlink_to(src / "a.ipynb")
    assert main(["student-edition", "--src", str(src), "--out", str(out)]) == 2
    _one_line(capsys.readouterr().err, f"is the input file {str(src / 'a.ipynb')!r}")
    assert (src / "a.ipynb").read_text() == before
    (out / "student" / "a.ipynb").unlink()
    assert main(["student-edition", "--src", str(src), "--out", str(out)]) == 0
    assert nbformat.read(out / "student" / "a.ipynb", as_version=4).cells[0].source == "x = 1"
    assert _leftovers(out / "student") == []


def test_a_long_file_name_still_gets_a_temporary_file(tmp_path):
    p = tmp_path / ("x" * 250 + ".csv")
    write_text_atomic(p, NEW)
    assert p.read_text() == NEW and _leftovers(tmp_path) == []


def test_ctrl_c_in_a_command_exits_130_and_keeps_the_old_file(tmp_path, monkeypatch, capsys):
    from ptsmc.cli.main import main

    out = tmp_path / "run.csv"
    out.write_text(OLD)
    real = _io.os.fsync

    def interrupted(fd):  # Ctrl-C arrives while the new file is being flushed
        real(fd)
        raise KeyboardInterrupt

    monkeypatch.setattr(_io.os, "fsync", interrupted)
    assert main(SIM + ["--csv", str(out)]) == 130
    assert capsys.readouterr().err == "ptsmc: interrupted\n"
    assert out.read_text() == OLD and _leftovers(tmp_path) == []


def test_reproduce_failing_part_way_replaces_nothing(tmp_path, monkeypatch, capsys):
    from ptsmc.audit import reproduce as rep
    from ptsmc.cli.main import main

    results = tmp_path / "data" / "results"
    results.mkdir(parents=True)
    (results / "metrics.csv").write_text(OLD)

    def full_disk_step(result, data, root, say):  # a later step fails after others wrote
        write_text_atomic(root / "figures" / "partial.png", "x")
        raise OutputError(f"{root / 'figures' / 'fig05.png'}: no space left on device")

    (tmp_path / "figures").mkdir()
    monkeypatch.setattr(rep, "STEPS", [rep.STEPS[0], full_disk_step])
    assert main(["reproduce", "--out", str(tmp_path), "--quiet"]) == 2
    err = capsys.readouterr().err
    _one_line(err, "fig05.png: no space left on device; no output was replaced (every file "
                   "keeps its previous content)")
    assert (results / "metrics.csv").read_text() == OLD  # the metrics step's file not renamed
    assert not (tmp_path / "figures" / "partial.png").exists()
    assert _leftovers(results) == [] and _leftovers(tmp_path / "figures") == []


def test_interrupt_during_the_renames_says_which_files_were_replaced(tmp_path, monkeypatch,
                                                                     capsys):
    files = [tmp_path / f"{k}.txt" for k in range(3)]
    for f in files:
        f.write_text(OLD)
    real, calls = os.replace, []

    def replace(src, dst):
        calls.append(dst)
        if len(calls) == 3:
            raise KeyboardInterrupt
        real(src, dst)

    monkeypatch.setattr(_io.os, "replace", replace)
    with pytest.raises(KeyboardInterrupt), staged_outputs():
        for f in files:
            write_text_atomic(f, "new\n")
    assert capsys.readouterr().err == (
        f"ptsmc: interrupted while renaming outputs; replaced: {files[0]}, {files[1]}; unchanged "
        f"(previous content kept): {files[2]}\n")
    assert [f.read_text() for f in files] == ["new\n", "new\n", OLD]  # old + complete new files
    assert _leftovers(tmp_path) == []


def test_atomic_write_never_replaces_a_device_or_a_read_only_file(tmp_path):
    with pytest.raises(OutputError, match="^/dev/null: not a regular file"):
        write_text_atomic("/dev/null", "x")
    assert not Path("/dev/null").is_file()  # still the device
    ro = tmp_path / "ro.txt"
    ro.write_text(OLD)
    ro.chmod(0o444)
    with pytest.raises(OutputError, match=r"ro\.txt: read-only"):
        write_text_atomic(ro, NEW)
    assert ro.read_text() == OLD and _leftovers(tmp_path) == []


# --------------------------------------------------------------------------------------------
# Every file of a data folder and of the data package is an input
# --------------------------------------------------------------------------------------------


def _data_copy(folder: Path) -> Path:
    from ptsmc.problem.dataset import DATA_FILES, packaged_data_folder

    folder.mkdir()
    for f in DATA_FILES:
        (folder / f).write_text((packaged_data_folder() / f).read_text())
    return folder


@pytest.mark.parametrize("name", ["bounds.toml", "__init__.py", "montecarlo.toml", "plant.toml"])
def test_no_output_may_be_a_file_of_the_data_package(tmp_path, capsys, name):
    """In a source checkout the data package (data/) lies outside ptsmc/: each of its files is
    still an input, directly, through a symbolic link, or as the folder of a command's data."""
    from ptsmc.cli.main import main
    from ptsmc.problem.dataset import packaged_data_folder

    target = packaged_data_folder() / name
    before = target.read_bytes()
    (tmp_path / "link.csv").symlink_to(target)
    for out in (target, tmp_path / "link.csv"):
        for extra in ([], ["--data", str(packaged_data_folder())]):
            assert main(SIM + extra + ["--csv", str(out)]) == 2
            _one_line(capsys.readouterr().err, f"is the input file {str(target)!r}")
        with pytest.raises(OutputError, match="is the input file"):
            check_outputs({"--csv": out})             # whatever inputs a caller names
    assert target.read_bytes() == before


def test_data_package_files_are_the_files_of_ptsmc_data():
    from ptsmc.problem.dataset import packaged_data_folder

    files = _io.data_package_files()
    assert _io.data_package_folder() == Path(os.path.realpath(packaged_data_folder()))
    names = [p.name for p in files]
    assert {"__init__.py", "bounds.toml", "gains.toml", "montecarlo.toml", "plant.toml",
            "scenarios.toml"} <= set(names)
    assert "results" not in names        # reproduce writes there in a source checkout


@pytest.mark.parametrize("name", ["bounds.toml", "montecarlo.toml", "plant.toml"])
def test_a_data_folders_input_names_are_refused_present_or_not(tmp_path, capsys, name):
    """``--data D --csv D/bounds.toml`` would turn the next command's bounds into a CSV (the
    optional files too, though D has none: the next load would read it)."""
    from ptsmc.cli.main import main

    data = _data_copy(tmp_path / "mydata")
    existed = (data / name).exists()
    assert main(SIM + ["--data", str(data), "--csv", str(data / name)]) == 2
    _one_line(capsys.readouterr().err, f"is the input file {str(data / name)!r}")
    assert (data / name).exists() == existed
    (tmp_path / "link.csv").symlink_to(data / name)   # a link to it, dangling or not
    assert main(SIM + ["--data", str(data), "--csv", str(tmp_path / "link.csv")]) == 2
    assert ("is the input file" if existed else "is a dangling symbolic link") in \
        capsys.readouterr().err
    # another file of the folder is the user's own: writing it twice is fine
    for _ in range(2):
        assert main(SIM + ["--data", str(data), "--csv", str(data / "run.csv")]) == 0
    capsys.readouterr()


def test_reproduce_refuses_a_result_linked_to_the_data_folders_bounds(tmp_path, capsys):
    from ptsmc.cli.main import main
    from ptsmc.problem.dataset import packaged_data_folder

    data = _data_copy(tmp_path / "mydata")
    (data / "bounds.toml").write_text((packaged_data_folder() / "bounds.toml").read_text())
    before = (data / "bounds.toml").read_text()
    out = tmp_path / "out"
    (out / "data" / "results").mkdir(parents=True)
    (out / "data" / "results" / "metrics.csv").symlink_to(data / "bounds.toml")
    assert main(["reproduce", "--data", str(data), "--out", str(out), "--no-figures"]) == 2
    cap = capsys.readouterr()
    assert cap.out == ""                                      # refused before any work
    _one_line(cap.err, f"is the input file {str(data / 'bounds.toml')!r}")
    assert (data / "bounds.toml").read_text() == before


def test_check_outputs_refuses_a_missing_input_path_and_names_bad_inputs(tmp_path):
    missing = tmp_path / "bounds.toml"
    with pytest.raises(OutputError, match="is the input file"):
        check_outputs({"--csv": missing}, inputs=[missing])
    assert not missing.exists()
    from ptsmc.errors import InputTypeError

    with pytest.raises(InputTypeError, match="inputs must be paths, got int 3"):
        check_outputs({"--csv": tmp_path / "x.csv"}, inputs=[3])


def test_check_target_is_the_command_line_check_for_a_python_writer(tmp_path):
    import io

    from ptsmc._util.atomic import check_target
    from ptsmc.problem.dataset import packaged_data_folder

    check_target(io.StringIO())                               # an open text file: nothing to check
    check_target(tmp_path / "new" / "x.csv")                  # missing folders: the writer makes them
    with pytest.raises(OutputError, match="folder .* does not exist"):
        check_target(tmp_path / "new" / "x.png", make_folders=False)
    cases = [(packaged_data_folder() / "gains.toml", "path .* is the input file"),
             (_io.package_folder() / "x.csv", "path .* is inside the installed ptsmc package"),
             (tmp_path, "is a folder; give a file name"),
             ("/dev/null", "is not a regular file"),
             ("", "path must name a file, got ''"),
             ("a\0b.csv", "contains a NUL byte"),
             (tmp_path / "mine.toml", "is the input file")]
    for path, match in cases:
        with pytest.raises(OutputError, match=match):
            check_target(path, inputs=[tmp_path / "mine.toml"])


def test_raise_on_signals_restores_the_previous_handlers():
    before = {s: signal.getsignal(s) for s in _io.EXIT_SIGNALS}
    with _io.raise_on_signals():
        assert all(signal.getsignal(s) is not before[s] for s in _io.EXIT_SIGNALS)
        with pytest.raises(SystemExit) as info:
            os.kill(os.getpid(), signal.SIGHUP)
            signal.sigtimedwait([], 0)  # let the handler run here
        assert info.value.code == 129
    assert {s: signal.getsignal(s) for s in _io.EXIT_SIGNALS} == before


def test_a_checkout_without_the_data_mapping_finds_its_data(monkeypatch):
    """``python -m ptsmc`` from the repository root with a wheel installed imports the checkout's
    ptsmc/, whose ptsmc.data is not mapped: the checkout's data/ beside it is the data package."""
    import importlib.resources

    from ptsmc._util import atomic

    real = importlib.resources.files

    def unmapped(name):
        if name == "ptsmc.data":
            raise ModuleNotFoundError("No module named 'ptsmc.data'")
        return real(name)

    monkeypatch.setattr(importlib.resources, "files", unmapped)
    assert atomic.data_package_folder() == (ROOT_DIR / "data").resolve()
    monkeypatch.setattr(atomic, "package_folder", lambda: ROOT_DIR / "nowhere" / "ptsmc")
    with pytest.raises(DataError, match="ptsmc.data"):
        atomic.data_package_folder()


def test_staged_outputs_blocks_do_not_nest():
    with staged_outputs():
        with pytest.raises(InputError, match=mentions("staged_outputs", "nested")):
            with staged_outputs():
                pass


def test_an_output_option_names_a_file_and_a_folder_without_nul(tmp_path):
    with pytest.raises(OutputError, match=mentions("--csv", "a file", "int 3")):
        check_output_file(3, "--csv")
    with pytest.raises(OutputError, match=mentions("--out", "NUL")):
        check_output_folder(str(tmp_path) + "/a\0b", "--out")
