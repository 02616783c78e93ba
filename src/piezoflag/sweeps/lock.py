"""The single-writer lock of a sweep store (``.NAME.lock`` beside the store).

One process at a time may write a store. The lock is a regular file beside the
store, opened with ``O_CREAT | O_NOFOLLOW`` (a planted symbolic link is never
followed, a hard link or any other kind of file is refused) and held with an
exclusive ``fcntl.flock`` for as long as the store is open. The kernel drops
the ``flock`` when its holder dies, however it dies, so the check and the
claim are one atomic step: of many processes started together on one store,
exactly one gets it. The file holds ``PID HOST`` of its holder, for the error
message of the others.

A lock file left by a process that no longer exists (SIGKILL, crash) is taken
over. A lock file that names a live process of this host is refused even when
its ``flock`` is free (it was written by an older piezoflag, which did not use
``flock``); one that names another host is refused (its liveness cannot be
checked from here). Descriptors of held locks are closed in forked children
(``os.register_at_fork``), so a pool worker that outlives its parent never
keeps the store locked.
"""

from __future__ import annotations

import errno
import fcntl
import os
import socket
import stat
from pathlib import Path

__all__ = ["StoreLock", "lock_path"]

#: Descriptors of the locks this process holds (closed in forked children).
_HELD: set[int] = set()


def _close_in_child() -> None:
    for fd in list(_HELD):
        try:
            os.close(fd)
        except OSError:
            pass
    _HELD.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_close_in_child)


def lock_path(store: Path) -> Path:
    """The lock file of a store: ``.NAME.lock`` in the store's parent."""
    return store.parent / f".{store.name}.lock"


def _alive(pid: int) -> bool:
    """Whether a process with this PID exists on this host."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _owner(text: str) -> tuple[int, str]:
    """``(pid, host)`` from a lock file's text (``"PID HOST"`` or ``"PID"``)."""
    parts = text.split()
    try:
        pid = int(parts[0]) if parts else 0
    except ValueError:
        pid = 0
    host = parts[1] if len(parts) > 1 else socket.gethostname()
    return pid, host


def _read(fd: int) -> str:
    try:
        return os.pread(fd, 256, 0).decode("utf-8", "replace")
    except OSError:
        return ""


class StoreLock:
    """An exclusive, non-following, PID-and-host-stamped lock of one store.

    Parameters
    ----------
    store
        The store directory; the lock is :func:`lock_path` of it.

    Raises
    ------
    ValueError
        Another live process holds the lock, or the lock path is a symbolic
        link or not a regular file.
    PermissionError
        The lock cannot be created (read-only directory); the caller decides
        whether a read-only open is enough.
    """

    def __init__(self, store: Path) -> None:
        self.path = lock_path(store)
        self.store = store
        self.fd: int | None = None
        self._acquire()

    def _open(self) -> int:
        flags = os.O_RDWR | os.O_CREAT | os.O_NONBLOCK
        flags |= getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
        try:
            fd = os.open(self.path, flags, 0o644)
        except OSError as exc:
            if exc.errno == errno.ELOOP or self.path.is_symlink():
                raise ValueError(
                    f"lock file {str(self.path)!r} of store {str(self.store)!r} is "
                    "a symbolic link; piezoflag never follows it: remove it and "
                    "run again."
                ) from None
            raise
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode) or st.st_nlink != 1:
            os.close(fd)
            raise ValueError(
                f"lock file {str(self.path)!r} of store {str(self.store)!r} is not "
                f"a plain file (mode {stat.filemode(st.st_mode)}, {st.st_nlink} "
                "links); piezoflag will not write into it: remove it and run again."
            )
        return fd

    def _refuse(self, fd: int, text: str) -> None:
        os.close(fd)
        pid, host = _owner(text)
        who = f"PID {pid} on host {host}" if pid else "an unknown process"
        raise ValueError(
            f"store {str(self.store)!r} is being written by another piezoflag "
            f"process ({who}); wait for it to finish, or delete "
            f"{str(self.path)!r} if that process is gone."
        )

    def _acquire(self) -> None:
        me, host = os.getpid(), socket.gethostname()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        for _ in range(20):
            fd = self._open()
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                busy = False
            except BlockingIOError:
                busy = True
            if busy:
                self._refuse(fd, _read(fd))
            # the file may have been unlinked (released) between open and flock
            try:
                now = os.stat(self.path, follow_symlinks=False)
            except FileNotFoundError:
                os.close(fd)
                continue
            st = os.fstat(fd)
            if (now.st_dev, now.st_ino) != (st.st_dev, st.st_ino):
                os.close(fd)
                continue
            text = _read(fd)
            pid, owner_host = _owner(text)
            if pid and pid != me and (owner_host != host or _alive(pid)):
                self._refuse(fd, text)
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{me} {host}\n".encode(), 0)
            os.fsync(fd)
            self.fd = fd
            _HELD.add(fd)
            return
        raise ValueError(
            f"could not lock store {str(self.store)!r}: {str(self.path)!r} keeps "
            "changing; is another program creating and deleting it?"
        )

    def release(self) -> None:
        """Remove the lock file and drop the lock (idempotent)."""
        fd, self.fd = self.fd, None
        if fd is None:
            return
        _HELD.discard(fd)
        try:
            now = os.stat(self.path, follow_symlinks=False)
            st = os.fstat(fd)
            if (now.st_dev, now.st_ino) == (st.st_dev, st.st_ino):
                self.path.unlink()
        except OSError:
            pass
        finally:
            os.close(fd)
