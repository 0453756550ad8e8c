"""Writing the user's disk safely (docs/interface.md, "Folder safety").

Every output folder is filled in a hidden temporary sibling and renamed into place only when complete
(:func:`write_folder`); every output file likewise (:func:`write_atomic`). An existing empty folder is a
fine destination; ``overwrite`` replaces only what this tool wrote (a folder holding the :data:`MARKER`
file, a file at a path it is told to write that is not a folder), never a user's folder; the final
rename never replaces a folder that appeared during the run.
"""
from __future__ import annotations

import ctypes
import errno
import os
import re
import shutil
import tempfile
from pathlib import Path, PurePosixPath

from hsds_mj.errors import InputError

#: The file that marks a folder as written by hsds-mj (``overwrite`` may replace only such a folder).
MARKER = ".hsds-mj"
MARKER_TEXT = b"hsds-mj output folder: hsds --overwrite may replace this folder and everything in it\n"
#: What a name read from a file or given as data may be where it becomes a file name (a sensor
#: parameter: data/NAME.DAT; a truth table: truth/NAME.parquet).
NAME_RE = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,63}")
_RENAME_NOREPLACE = 1
_AT_FDCWD = -100


def is_ours(folder) -> bool:
    """Whether ``folder`` is a folder hsds-mj wrote (it holds the marker file)."""
    return (Path(folder) / MARKER).is_file()


def _existing_ancestor(path: Path) -> Path:
    p = path.absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def check_writable(path, key: str = "out") -> Path:
    """Raise InputError unless the folder that would hold ``path`` can be created and written to."""
    path = Path(path)
    base = _existing_ancestor(path.parent)
    if not base.is_dir():
        raise InputError(path, key, str(path), f"a path under a folder ({base} is a file)")
    try:                                            # os.access says yes to root on read-only mounts
        os.rmdir(tempfile.mkdtemp(prefix=".hsds-mj-probe-", dir=base))
    except OSError as exc:
        raise InputError(path, key, str(path), f"a location you can write to ({base}: {exc.strerror})") from None
    return path


def check_out_dir(out_dir, overwrite: bool, key: str = "out_dir") -> Path:
    """Raise InputError unless :func:`write_folder` may write ``out_dir``: a new path, an empty folder,
    or (with ``overwrite``) a folder hsds-mj wrote; and its location must be writable. Call it before
    long work, so that bad output paths are refused at once."""
    out = Path(out_dir)
    if out.is_symlink():
        raise InputError(out, key, str(out), "a folder, not a symbolic link")
    if out.exists():
        if not out.is_dir():
            raise InputError(out, key, str(out), "a folder to write (this is a file: hsds-mj never replaces a file "
                                                 "with a folder)")
        try:
            empty = not any(out.iterdir())
        except OSError as exc:
            raise InputError(out, key, str(out), f"a folder you can read and write ({exc.strerror})") from None
        if not empty:
            if not overwrite:
                raise InputError(out, key, str(out), "a folder that does not exist yet or is empty "
                                                     "(or overwrite=True, --overwrite, to replace one hsds-mj wrote)")
            if not is_ours(out):
                raise InputError(out, key, str(out), f"a folder hsds-mj wrote (it holds no {MARKER} marker): "
                                                     "--overwrite replaces only those, never a folder of yours")
    return check_writable(out, key)


def check_apart(out, source, key: str = "out") -> None:
    """InputError if the output ``out`` is the input folder ``source`` or holds it (writing ``out`` would
    replace what is being read)."""
    o, src = Path(out).absolute().resolve(), Path(source).absolute().resolve()
    if src == o or src.is_relative_to(o):
        raise InputError(out, key, str(out), f"a folder apart from the input {source} (it would be replaced)")


def _rename_noreplace(src: Path, dst: Path) -> None:
    """Rename the folder ``src`` to ``dst``, which may be missing or an empty folder; FileExistsError if
    ``dst`` holds anything (a rename onto a folder fails unless it is empty; onto a missing name it is
    renameat2 RENAME_NOREPLACE on Linux, so a folder that appears meanwhile is never replaced)."""
    if dst.is_dir() and not dst.is_symlink():
        try:
            os.rename(src, dst)
        except OSError as exc:
            if exc.errno in (errno.ENOTEMPTY, errno.EEXIST):
                raise FileExistsError(exc.errno, exc.strerror, str(dst)) from None
            raise
        return
    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        renameat2 = None
    if renameat2 is not None:
        if renameat2(_AT_FDCWD, os.fsencode(src), _AT_FDCWD, os.fsencode(dst), _RENAME_NOREPLACE) == 0:
            return
        err = ctypes.get_errno()
        if err == errno.EEXIST:
            raise FileExistsError(err, os.strerror(err), str(dst))
        if err not in (errno.EINVAL, errno.ENOSYS):       # EINVAL: a file system without the flag
            raise OSError(err, os.strerror(err), str(dst))
    if os.path.lexists(dst):
        raise FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST), str(dst))
    os.rename(src, dst)


def _appeared(out: Path) -> InputError:
    return InputError(out, "out_dir", str(out), "a folder nothing else writes to at the same time (it appeared "
                                                "during this run; nothing was replaced)")


def write_folder(out_dir, overwrite: bool, fill) -> Path:
    """Run ``fill(folder)`` on a hidden temporary sibling of ``out_dir``, add the :data:`MARKER` file and
    rename it to ``out_dir`` when ``fill`` returns; on any failure remove it and leave ``out_dir`` as it
    was. ``out_dir`` must pass :func:`check_out_dir`; with ``overwrite`` the folder hsds-mj wrote that is
    there at the start is replaced, but a folder that appears there during the run never is (InputError).
    Returns ``out_dir``."""
    out = check_out_dir(out_dir, overwrite)
    replaces = overwrite and out.is_dir() and any(out.iterdir())     # only what was there at the start
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    except OSError as exc:
        raise InputError(out, "out_dir", str(out), f"a location you can write to ({exc.strerror})") from None
    try:
        fill(tmp)
        (tmp / MARKER).write_bytes(MARKER_TEXT)
        os.chmod(tmp, 0o755)
        if not (replaces and is_ours(out)):
            try:
                _rename_noreplace(tmp, out)
            except FileExistsError:
                raise _appeared(out) from None
        else:
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
            os.rename(out, old / "previous")
            try:
                _rename_noreplace(tmp, out)
            except BaseException:
                os.rename(old / "previous", out)
                raise
            finally:
                shutil.rmtree(old, ignore_errors=True)
    except FileExistsError:
        shutil.rmtree(tmp, ignore_errors=True)
        raise _appeared(out) from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out


#: The largest text input read whole (a scenario, a sensor spec, a presets file) [bytes].
MAX_TEXT_BYTES = 16 * 2 ** 20


def check_input_file(path, key: str = "<file>", max_bytes: int | None = MAX_TEXT_BYTES) -> Path:
    """``path`` if it is a regular file (not a folder, device or pipe, which could block or never end) of
    at most ``max_bytes``, else InputError naming it."""
    path = Path(path)
    try:
        ok, size = path.is_file(), path.stat().st_size if path.is_file() else 0
    except (OSError, RuntimeError) as exc:
        raise InputError(path, key, str(path), f"a readable file ({exc})") from None
    if not ok:
        what = ("Is a directory" if path.is_dir() else os.strerror(errno.ENOENT) if not path.exists()
                else "a pipe or device, not a regular file")
        raise InputError(path, key, what, "a readable regular file")
    if max_bytes is not None and size > max_bytes:
        raise InputError(path, key, f"{size} bytes", f"a file of at most {max_bytes} bytes")
    return path


def check_name(name, key: str, file="write_dataset()") -> str:
    """``name`` if it is a valid parameter / table name (:data:`NAME_RE`), else InputError."""
    if not isinstance(name, str) or not NAME_RE.fullmatch(name):
        raise InputError(file, key, name, "a name of letters, digits and '_' starting with a letter "
                                          "(at most 64 characters: it becomes a file name)")
    return name


def inside(root, *parts) -> Path:
    """``root`` joined with ``parts`` (relative POSIX pieces), asserted to stay inside ``root``."""
    root = Path(root)
    rel = PurePosixPath(*parts)
    target = root.joinpath(*rel.parts)
    if rel.is_absolute() or ".." in rel.parts or not target.resolve().is_relative_to(root.resolve()):
        raise InputError(root, "path", str(rel), "a relative path that stays inside the output folder")
    return target


def check_file(path, overwrite: bool, key: str = "out") -> Path:
    """Raise InputError unless :func:`write_atomic` may write the file ``path``: not a folder, not an
    existing file unless ``overwrite``, in a writable location. Call it before long work."""
    path = Path(path)
    if path.is_dir():
        raise InputError(path, key, str(path), "a file name (this is a folder)")
    if path.exists() and not overwrite:
        raise InputError(path, key, str(path), "a file that does not exist yet (or --overwrite to replace it)")
    return check_writable(path, key)


def write_atomic(path, write, overwrite: bool = True) -> Path:
    """Call ``write(tmp)`` on a hidden sibling of ``path`` and rename it to ``path`` when it returns (on a
    failure ``path`` is left as it was). A folder at ``path`` is refused; so is an existing file unless
    ``overwrite``."""
    path = check_file(path, overwrite)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    except OSError as exc:
        raise InputError(path, "out", str(path), f"a location you can write to ({exc.strerror})") from None
    os.close(fd)
    tmp = Path(name)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path
