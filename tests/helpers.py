"""Helpers shared by test modules (not fixtures)."""

from __future__ import annotations


def data_file_with(name: str, table: str, key: str, value: str | None) -> str:
    """The text of the real ``data/<name>`` with ``key`` of ``[table]`` set to ``value``
    (a TOML literal) or, with ``value=None``, deleted: a complete file with one change."""
    from ptsmc._config import DATA_DIR

    out, current, done = [], None, False
    for line in (DATA_DIR / name).read_text().splitlines():
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            current = s[1:-1]
        elif current == table and s.split("=")[0].strip() == key and "=" in s:
            done = True
            if value is not None:
                out.append(f"{key} = {value}")
            continue
        out.append(line)
    if not done:
        raise KeyError(f"{name} has no key {key} in [{table}]")
    return "\n".join(out) + "\n"
