"""The one way the benchmark scripts write their tables into ``benchmarks/RESULTS.md``.

Each script owns one section of RESULTS.md, named after the script, and replaces it on each run
(the other sections are kept as they are). A section opens with when and where it was measured:
the UTC date and time, the machine (CPU model, logical cores, load average at the start) and the
versions that matter (Python, numpy, numba), then the command that produced it, then the script's
tables. The file is rewritten atomically (``ptsmc._util.atomic``) under a lock, so two scripts
finishing at once both land and a reader never sees a torn file. Nothing in RESULTS.md is typed by
hand.

Usage in a script::

    from results import Section

    sec = Section("bench_simd.py", "ptsmc's kernel against the SIMD C limit", argv=sys.argv[1:])
    sec.table(["rows", "steps/s"], [["10,000", "3.8e7"]], caption="...")
    sec.write()          # or sec.write(False) under --no-write: printed only
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import fcntl
import os
import platform
import re
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path

from ptsmc._util.atomic import write_text_atomic

RESULTS = Path(__file__).with_name("RESULTS.md")

_HEADER = """# Benchmark results

Written by the scripts in `benchmarks/` (each replaces its own section when it runs, through
`benchmarks/results.py`); not edited by hand. Each section says when and on which machine it was
measured. Wall-clock numbers depend on what else runs on the machine: compare ratios measured back
to back in one run, not numbers from different sections or days.
"""

_BEGIN = "<!-- begin {name} -->"
_END = "<!-- end {name} -->"
_SECTION = re.compile(r"<!-- begin (?P<name>[^ ]+) -->\n.*?<!-- end (?P=name) -->\n", re.DOTALL)


def _cpu_model() -> str:
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def _version(module: str) -> str:
    try:
        from importlib.metadata import version

        return version(module)
    except Exception:  # noqa: BLE001 -- not installed: say so
        return "not installed"


def load_average() -> str:
    """The 1, 5 and 15 minute load averages, as ``uptime`` prints them."""
    return " ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "n/a"


def machine() -> str:
    """One line: CPU, logical cores, load average, OS, Python, numpy and numba versions."""
    load = load_average()
    return (f"{_cpu_model()}, {os.cpu_count()} logical cores, load average {load} at the start; "
            f"{platform.system()} {platform.release()}; Python {platform.python_version()}, "
            f"numpy {_version('numpy')}, numba {_version('numba')}")


def markdown_table(header: Sequence[str], rows: Iterable[Sequence[object]]) -> str:
    """A GitHub-flavoured markdown table (cells converted with ``str``)."""
    lines = ["| " + " | ".join(map(str, header)) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


class Section:
    """One script's section of RESULTS.md, built up and then written (or printed) at once.

    Parameters
    ----------
    script : str
        The script's file name (``bench_simd.py``): the section's name and heading.
    title : str
        What the script measures, one line.
    argv : sequence of str
        The script's arguments, shown in the section as the command that produced it.
    """

    def __init__(self, script: str, title: str, argv: Sequence[str] = ()):
        self.script = script
        self.started = _dt.datetime.now(_dt.UTC)
        self.machine = machine()
        command = " ".join(["python", f"benchmarks/{script}", *argv])
        self.parts = [f"## {script}: {title}\n",
                      f"Measured {self.started:%Y-%m-%d %H:%M} UTC on {self.machine}.\n"
                      f"Command: `{command}`.\n"]

    def text(self, paragraph: str) -> None:
        """Add a paragraph (printed as it is)."""
        self.parts.append(paragraph.rstrip() + "\n")

    def table(self, header: Sequence[str], rows: Iterable[Sequence[object]], caption: str = "") -> None:
        """Add a table, with an optional caption paragraph above it."""
        if caption:
            self.text(caption)
        self.parts.append(markdown_table(header, rows))

    def render(self) -> str:
        """The section as it goes into RESULTS.md, between its begin and end markers."""
        body = "\n".join(self.parts)
        return f"{_BEGIN.format(name=self.script)}\n{body}\n{_END.format(name=self.script)}\n"

    def write(self, to_file: bool = True, path: Path = RESULTS) -> None:
        """Print the section and, unless ``to_file`` is false, replace it in ``path``."""
        self.text(f"Load average at the end: {load_average()}.")
        text = self.render()
        print("\n" + text)
        if to_file:
            replace_section(self.script, text, path)
            print(f"wrote the {self.script} section of {path}")


def replace_section(name: str, text: str, path: Path = RESULTS) -> None:
    """Replace (or add) section ``name`` of ``path`` with ``text``; sections stay sorted by name.

    Read-modify-write under an exclusive lock on ``path.lock``; the new file is written
    atomically.
    """
    lock = path.with_name(f".{path.name}.lock")
    with open(lock, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        old = path.read_text() if path.exists() else ""
        sections = {m.group("name"): m.group(0) for m in _SECTION.finditer(old)}
        sections[name] = text
        write_text_atomic(path, _HEADER + "".join("\n" + sections[k] for k in sorted(sections)))


def add_write_option(parser) -> None:
    """Add ``--no-write`` (print the tables, leave RESULTS.md alone) to an argparse parser."""
    parser.add_argument("--no-write", dest="write", action="store_false",
                        help=f"print the tables only; do not update {RESULTS.name}")


if __name__ == "__main__":  # pragma: no cover - a reminder, not a command
    sys.exit("import this module from a benchmark script (see its docstring)")
