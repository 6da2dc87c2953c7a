"""binder/requirements.txt: what a student installs (the library and the course), with the pins of
environment.txt for every dependency of the two distributions."""

from __future__ import annotations

import tomllib

from helpers import ROOT_DIR


def _lines(path):
    return [ln.split("#", 1)[0].strip() for ln in path.read_text().splitlines()
            if ln.split("#", 1)[0].strip()]


def test_binder_installs_the_library_and_the_course_with_the_pins():
    binder = _lines(ROOT_DIR / "binder" / "requirements.txt")
    assert binder[-2:] == [".", "./course"]
    pins = {ln.split("==")[0].split("[")[0].lower(): ln for ln in _lines(ROOT_DIR / "environment.txt")
            if "==" in ln}
    deps = set()
    for path in (ROOT_DIR / "pyproject.toml", ROOT_DIR / "course" / "pyproject.toml"):
        for dep in tomllib.loads(path.read_text())["project"]["dependencies"]:
            deps.add(dep.split("[")[0].split("=")[0].split("<")[0].split(">")[0].strip().lower())
    deps -= {"ptsmc"}                          # "."
    assert sorted(binder[:-2]) == sorted(pins[d] for d in deps)
    assert not any(x in " ".join(binder) for x in ("sphinx", "ruff", "import-linter", "dask"))
