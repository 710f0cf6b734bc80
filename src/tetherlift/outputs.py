"""Output folders that one run owns and files that are whole or absent.

* :func:`atomic_path`: every result file is written under a unique temporary name beside
  it and renamed over it when complete (a rename replaces a symbolic link at that name, it
  never writes through it): a reader sees the old file or the new one, never a mix, and two
  writers never share a temporary file.
* :class:`OutputLock`: a run or a campaign holds ``.tetherlift.lock`` in its folder (an
  exclusive ``flock``, the owner's PID and command written in it) for as long as it writes
  there. A second one is refused with the owner's PID. A lock whose owner died is stale:
  the kernel released the ``flock`` with the process, and the next run takes it over.
* :func:`owned_dir`: a folder inside the output, refused when it is a symbolic link.
"""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import socket
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from tetherlift.errors import ConfigError

try:
    import fcntl
except ImportError:  # not POSIX: the lock file alone, its PID checked
    fcntl = None

LOCK_NAME = ".tetherlift.lock"


@contextlib.contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A unique temporary path beside ``path`` (same suffix, so that writers choosing a
    format by it still do), renamed to ``path`` when the block ends without an error and
    removed otherwise."""
    path = Path(path)
    temporary = path.with_name(f".{path.stem}.{secrets.token_hex(6)}.part{path.suffix}")
    try:
        yield temporary
        os.replace(temporary, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            temporary.unlink()


def write_text_atomic(path: Path, text: str) -> None:
    """``text`` into ``path``, atomically (:func:`atomic_path`)."""
    with atomic_path(path) as temporary:
        temporary.write_text(text)


def owned_dir(path: Path) -> Path:
    """``path`` made a directory (with its parents); a ConfigError if it is a symbolic link
    (an output folder's insides are written, never followed elsewhere)."""
    path = Path(path)
    if path.is_symlink():
        raise ConfigError(f"--out: {str(path)!r} is a symbolic link; not writing through it")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ConfigError(f"--out: cannot write {str(path)!r}: {err.strerror}") from None
    return path


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class OutputLock:
    """Hold ``folder/.tetherlift.lock`` while writing into ``folder`` (see the module
    docstring); a ConfigError naming the owner if another process holds it."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self.path = self.folder / LOCK_NAME
        self._fd: int | None = None

    def _owner(self) -> str:
        try:
            owner = json.loads(self.path.read_text() or "{}")
        except (OSError, ValueError):
            owner = {}
        pid = owner.get("pid", "?")
        command = owner.get("command", "another tetherlift command")
        return f"PID {pid} ({command}, since {owner.get('started', '?')})"

    def _refuse(self) -> None:
        raise ConfigError(
            f"--out: {str(self.folder)!r} is in use by {self._owner()}; wait for it to end or "
            "write elsewhere"
        )

    def acquire(self) -> OutputLock:
        owned_dir(self.folder)
        if self.path.is_symlink():
            raise ConfigError(f"--out: {str(self.path)!r} is a symbolic link; not following it")
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o644)
            if fcntl is not None:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    os.close(fd)
                    self._refuse()
                # the file may have been removed by its last owner between open and flock
                try:
                    same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
                except FileNotFoundError:
                    same = False
                if not same:
                    os.close(fd)
                    continue
            else:
                text = os.read(fd, 4096).decode(errors="replace")
                pid = json.loads(text).get("pid") if text.strip().startswith("{") else None
                if pid not in (None, os.getpid()) and _alive(int(pid)):
                    os.close(fd)
                    self._refuse()
            break
        owner = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "command": " ".join(["tetherlift", *sys.argv[1:]])[:200],
            "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        }
        os.ftruncate(fd, 0)
        os.write(fd, (json.dumps(owner) + "\n").encode())
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is None:
            return
        with contextlib.suppress(FileNotFoundError):
            self.path.unlink()  # before the flock goes: a waiting open sees a new file
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> OutputLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()
