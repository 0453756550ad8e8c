"""Files and folders written whole or not at all."""
from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from hsds_mj.errors import InputError


def write_atomic(path, write) -> Path:
    """Call ``write(tmp)`` on a hidden sibling of ``path`` and rename it to ``path`` when it returns."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    write(tmp)
    os.replace(tmp, path)
    return path


def write_folder(out_dir, overwrite: bool, fill) -> Path:
    """Run ``fill(folder)`` on a hidden sibling of ``out_dir`` and rename it into place when it returns;
    on any failure remove it and leave ``out_dir`` as it was."""
    out = Path(out_dir)
    if out.exists() and not overwrite:
        raise InputError(out, "out_dir", str(out), "a folder that does not exist yet (or overwrite=True, --overwrite)")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    try:
        fill(tmp)
        os.chmod(tmp, 0o755)
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
            os.replace(out, old / "previous")
            try:
                os.replace(tmp, out)
            except BaseException:
                os.replace(old / "previous", out)
                raise
            finally:
                shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out
