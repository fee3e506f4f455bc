"""Output folders that cannot lose or mix results: atomic files and one writer at a time.

Every file a run or a sweep writes goes through :func:`atomic_path`: it is
written under a temporary name in the same folder and renamed over the
final name, so a reader never sees half a file and a kill leaves either the
old file or the new one. :class:`FolderLock` excludes a second writer: it
holds an exclusive ``flock`` on ``DIR/.safeadmit.lock`` for as long as the
writer runs; the operating system releases it when the process ends, even
by ``SIGKILL``, so a lock is never left stale.
"""

import contextlib
import fcntl
import os
import pathlib

from safeadmit_drake.errors import ScenarioError

LOCK_NAME = ".safeadmit.lock"


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; on success rename it over ``path``.

    The temporary name keeps the suffix, so writers that infer a format from
    it (matplotlib, numpy) still work. On an exception, or when nothing was
    written, ``path`` is left as it was and no temporary file remains.
    """
    path = pathlib.Path(path)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        yield tmp
        if tmp.exists():
            os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def atomic_write_text(path, text):
    """Write ``text`` to ``path`` through :func:`atomic_path`."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


class FolderLock:
    """An exclusive, non-blocking lock on an output folder (a context manager).

    Parameters
    ----------
    folder : path-like
        Created if needed.
    field : str
        The option named in the error, ``--out`` by default.

    Raises
    ------
    ScenarioError
        On entry, when another process holds the lock; the message gives
        its process id.
    """

    def __init__(self, folder, field="--out"):
        self.folder = pathlib.Path(folder)
        self.field = field
        self._stream = None

    def __enter__(self):
        self.folder.mkdir(parents=True, exist_ok=True)
        stream = open(self.folder / LOCK_NAME, "a+")
        try:
            fcntl.flock(stream, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            stream.seek(0)
            holder = stream.read().strip() or "unknown"
            stream.close()
            raise ScenarioError(
                self.field,
                f"another safeadmit process (pid {holder}) is writing into {self.folder}; "
                "wait for it to finish or choose another folder",
            ) from None
        stream.seek(0)
        stream.truncate()
        stream.write(str(os.getpid()))
        stream.flush()
        self._stream = stream
        return self

    def __exit__(self, *exc):
        self._stream.close()  # closing the descriptor releases the flock
        self._stream = None
        return False
