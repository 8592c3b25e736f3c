"""Outputs that survive interruption: JSON-safe values, atomic files and file sets, folder locks.

A reader (or a restarted run) sees either the previous complete output or the new complete
output, whatever moment a SIGINT or SIGKILL hits:

- one file: written under a temporary name in the same folder, then renamed over the old one;
- a set of files (result.json, fields.npz, fields.xdmf + .h5): written into a fresh sibling
  folder, which is then exchanged with the output folder in one renameat2(RENAME_EXCHANGE)
  call (Linux), or renamed into place when there was no output folder yet;
- a folder shared by long commands (`verification all`): an flock on DIR/.lock holding the
  owner's pid. The kernel drops the lock when its owner dies, so a lock file left by a killed
  run is stale by construction and is taken over.
"""

from __future__ import annotations

import ctypes
import errno
import fcntl
import json
import math
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

LOCK_NAME = ".lock"
_STAGE = ".stage"  # prefix of the folders a set is written into before the swap


def jsonable(x, drop: frozenset[str] = frozenset()):
    """A JSON-safe copy: arrays to lists, numpy scalars to Python, non-finite floats to None
    (strict JSON has no NaN or Infinity), keys in `drop` left out, anything else as text."""
    if isinstance(x, dict):
        return {str(k): jsonable(v, drop) for k, v in x.items() if k not in drop}
    if isinstance(x, (list, tuple)):
        return [jsonable(v, drop) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist(), drop)
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, str) or x is None:
        return x
    return str(x)


def dumps(data, indent: int | None = 1, drop: frozenset[str] = frozenset()) -> str:
    return json.dumps(jsonable(data, drop), indent=indent, allow_nan=False)


def atomic_write(path: Path, write: Callable[[str], None]) -> None:
    """Call write(tmp) on a temporary name beside `path`, then rename it over `path`."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_json_atomic(path: Path, data, indent: int | None = 1) -> None:
    """JSON through a temporary file and a rename: readers never see half a file."""
    text = dumps(data, indent)
    atomic_write(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    return True


def _sweep(folder: Path, prefix: str) -> None:
    """Remove staging folders left behind by killed writers (their pid no longer runs)."""
    for p in folder.iterdir():
        if not p.name.startswith(prefix + "."):
            continue
        pid = p.name[len(prefix) + 1:].partition(".")[0]
        if pid.isdigit() and p.is_dir() and not _alive(int(pid)):
            shutil.rmtree(p, ignore_errors=True)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths in one system call; False where the system cannot (then nothing moved)."""
    libc = ctypes.CDLL(None, use_errno=True)
    if not hasattr(libc, "renameat2"):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if libc.renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.EXDEV, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


@contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Hold SIGINT back (main thread only) so a handful of renames finish together."""
    main = threading.current_thread() is threading.main_thread()
    if main:
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        if main:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def write_set(out: Path, names: Iterable[str], write: Callable[[Path], None]) -> None:
    """Write the files `names` into folder `out` as one set: write(stage) fills a fresh folder,
    which then replaces the previous set in one step.

    The swap needs `out` to hold nothing but this set (a fresh folder, or one written by
    this function before), not to be the working directory, and a writable parent. Otherwise
    the files are renamed into `out` one by one with SIGINT held back: Ctrl-C still leaves a
    complete set, a SIGKILL inside those few microseconds can leave a mixed one.
    """
    out = Path(os.path.realpath(out))
    names = tuple(names)
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "not a folder", str(out))
    prefix = f".{out.name}{_STAGE}"
    _sweep(out.parent, prefix)
    if out.is_dir():
        _sweep(out, _STAGE)
    swappable = (not out.exists() or _only(out, names)) and os.access(out.parent,
                                                                      os.W_OK | os.X_OK)
    home = out.parent if swappable else out
    stage = Path(tempfile.mkdtemp(dir=home, prefix=f"{prefix if swappable else _STAGE}."
                                  f"{os.getpid()}."))
    try:
        write(stage)
        missing = [n for n in names if not (stage / n).is_file()]
        if missing:
            raise RuntimeError(f"write_set: {missing} not written")
        os.chmod(stage, 0o777 & ~_umask())  # mkdtemp made it 0700
        if swappable and _commit_swap(stage, out):
            return
        out.mkdir(exist_ok=True)
        with _sigint_deferred():
            for n in names:
                os.replace(stage / n, out / n)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _only(folder: Path, names: tuple[str, ...]) -> bool:
    """True when `folder` holds nothing but files of the set and may be renamed."""
    try:
        here = Path(os.getcwd()).resolve()
    except OSError:
        here = None
    if here is not None and (here == folder or folder in here.parents):
        return False
    if os.path.ismount(folder):
        return False
    return all(p.name in names and p.is_file() for p in folder.iterdir())


def _commit_swap(stage: Path, out: Path) -> bool:
    """Put `stage` at `out` in one step; the previous set ends up at `stage` (removed later)."""
    if not out.exists():
        try:
            os.rename(stage, out)
            return True
        except OSError as exc:  # created meanwhile by someone else: swap instead
            if exc.errno not in (errno.EEXIST, errno.ENOTEMPTY):
                raise
    return _exchange(stage, out)


class FolderBusy(Exception):
    """Another live process holds the folder's lock."""


@contextmanager
def folder_lock(folder: Path) -> Iterator[Path]:
    """Hold an exclusive lock on `folder` (DIR/.lock, with the owner's pid) while inside;
    raise FolderBusy at once if a live process holds it."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / LOCK_NAME
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            owner = os.read(fd, 64).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            raise FolderBusy(f"{folder} is in use by another `verification all` (pid {owner}); "
                             "wait for it to finish or use another --out") from None
        try:  # the lock belongs to the file now at `path` (a releasing owner unlinks it)
            same = os.path.samestat(os.fstat(fd), os.stat(path))
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield path
    finally:
        try:
            os.unlink(path)
        finally:
            os.close(fd)
