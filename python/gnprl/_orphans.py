"""No orphans: a worker process (the benchmark study's, its tuner's, ``gnprl.evolve``'s
``vectorization="async"`` copies) ends within about a second of its parent's death, rather than
training on to the end and writing into a run directory nobody reads.

:func:`watch_parent` runs in the worker (a process pool's ``initializer``): a daemon thread that
polls the parent's pid (a dead parent's children are handed to another, so ``os.getppid()``
changes) and then ends the process with :data:`ORPHANED`. It polls rather than asking the kernel
(Linux's ``PR_SET_PDEATHSIG`` fires when the *thread* that started the worker ends, which in a
process pool is not the parent's life) and it works while the worker's main thread is in Rust
with the GIL released.

Invariants: a file the worker writes through :func:`writing` is never cut short by the watch
(it waits for the write to end); the temporary directories of
:func:`temporary_directory` and :func:`remove_if_orphaned` are removed before the process ends.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import threading
import time
from typing import Iterator

#: The exit status of a worker that ended because its parent had died.
ORPHANED = 75
#: Seconds between two looks at the parent.
POLL_SECONDS = 0.25

_writing = threading.Lock()
_temporary: set = set()


def watch_parent(parent: int) -> None:
    """Ends this process soon after process ``parent`` (its parent) is gone. Idempotent, and
    nothing in ``parent`` itself (a pool may call its workers' set-up there too, as
    ``gymnasium.vector.AsyncVectorEnv`` makes one environment in the parent for its spaces)."""
    if parent == os.getpid() or any(t.name == "gnprl-watch-parent" for t in threading.enumerate()):
        return

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(POLL_SECONDS)
        with _writing:
            for path in list(_temporary):
                _remove(path)
            os._exit(ORPHANED)

    threading.Thread(target=watch, name="gnprl-watch-parent", daemon=True).start()


def _remove(path: str) -> None:
    """Removes a directory that another thread of this process (a run in Rust, the GIL released)
    may still be writing into: a file it creates after the listing makes one pass fail, so
    passes are repeated until the directory is gone (its writes then fail: the process is
    ending)."""
    for _ in range(50):
        shutil.rmtree(path, ignore_errors=True)
        if not os.path.exists(path):
            return
        time.sleep(0.01)


@contextlib.contextmanager
def writing() -> Iterator[None]:
    """Holds off the watch while a file is written, so that it is never left half-written."""
    with _writing:
        yield


def remove_if_orphaned(path: str) -> None:
    """Registers a temporary directory for the watch to remove (one whose owner removes it
    otherwise, e.g. a ``TemporaryDirectory`` kept in an object)."""
    _temporary.add(path)


@contextlib.contextmanager
def temporary_directory(prefix: str) -> Iterator[str]:
    """A temporary directory, removed on leaving, and also if the watch ends the process (made
    and registered under the watch's lock, so that no directory escapes it)."""
    with _writing:
        path = tempfile.mkdtemp(prefix=prefix)
        _temporary.add(path)
    try:
        yield path
    finally:
        with _writing:
            _temporary.discard(path)
            shutil.rmtree(path, ignore_errors=True)
