"""Single files written whole or not at all."""
from __future__ import annotations

import os
from pathlib import Path


def write_atomic(path, write) -> Path:
    """Call ``write(tmp)`` on a hidden sibling of ``path`` and rename it to ``path`` when it returns."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    write(tmp)
    os.replace(tmp, path)
    return path
