"""The package's one TOML reader and one TOML writer (tomllib and tomli-w).

:func:`read_toml` turns every failure into an :class:`~hsds_mj.errors.InputError` with the key
``'<file>'``, naming the file, and for a syntax error the line and column (tomllib's text);
:func:`dumps_toml` writes tables with leading and trailing comments, which TOML writers do not keep.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import tomli_w

from hsds_mj.errors import InputError
from hsds_mj.io.files import check_input_file


def read_toml(path, what: str) -> dict:
    """The tables of the TOML file ``path``; ``what`` names the kind of file for the error ('scenario
    file': "a readable UTF-8 TOML scenario file")."""
    allowed = f"a readable UTF-8 TOML {what}"
    p = Path(path).expanduser()
    try:
        p = p.resolve()
    except (OSError, RuntimeError) as exc:
        raise InputError(p, "<file>", str(exc), allowed) from None
    check_input_file(p)
    try:
        return tomllib.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError(p, "<file>", str(exc), allowed) from None


def dumps_toml(tables: dict, header=(), comments: dict | None = None) -> str:
    """TOML text of ``tables`` (tomli-w: plain Python values, arrays one item a line), headed by the
    ``header`` lines as comments; ``comments`` maps a dotted key ('vehicle.main_cd', bare key parts) to
    a comment at the end of its line."""
    comments = comments or {}
    lines, section = [f"# {line}".rstrip() for line in header], ""
    for line in tomli_w.dumps(tables).splitlines():
        if line.startswith("["):                     # a table header; array items are indented
            section = line.strip("[]")
        key = line.partition(" = ")[0] if " = " in line and not line.startswith(" ") else None
        dotted = f"{section}.{key}" if section else key
        lines.append(f"{line}  # {comments[dotted]}" if key is not None and dotted in comments else line)
    return "\n".join(lines) + "\n"
