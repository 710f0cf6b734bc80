"""The two decorators the compiled kernels use, a warm-up for real-time callers, and the
notice a slow first compilation gives (:func:`compile_notice`).

``kernel`` is ``numba.njit(cache=True, _nrt=False)``: compiled once, cached on disk, and
without numba's reference-counting runtime. The kernels never allocate (scratch space comes
in a :class:`~tetherlift.sim.layout.Workspace`); with the runtime, every array in every tuple
argument is reference-counted on every inner call, which made a 4-UAV step five times slower
(``tetherlift bench sim`` shows the figures). A kernel that needs to allocate cannot compile
under this decorator: that is the point.

``inline_kernel`` is the same, inlined into its callers at numba's IR level. A call still
copies its tuple arguments: a planner step copied its 40-field params and 30-array state into
each helper it called, 0.1-0.3 us of a 0.9 us step; the small helpers called every step are
inlined instead.
"""

import logging
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from numba import njit, typeof
from numba.core.registry import CPUDispatcher

log = logging.getLogger("tetherlift.compile")
QUIET_S = 3.0  # a compilation (or a load from the cache) this short says nothing
PROGRESS_EVERY_S = 15.0
FIRST_GUESS_S = 60.0  # what a cold compilation is said to take before one was measured

kernel = njit(cache=True, _nrt=False)
inline_kernel = njit(cache=True, _nrt=False, inline="always")


def warm_up(function, *args) -> None:
    """Compile ``function`` for these arguments (or load it from the cache) without calling
    it, if numba compiles it: a real-time caller does this before its first deadline."""
    if isinstance(function, CPUDispatcher):
        function.compile(tuple(typeof(a) for a in args))


@contextmanager
def compile_notice(
    what: str, record: Path, quiet_s: float = QUIET_S, every_s: float = PROGRESS_EVERY_S
) -> Iterator[None]:
    """Around a call that may compile ``what``: if it takes longer than ``quiet_s``, say
    so on the ``tetherlift.compile`` logger (which the command line prints) with the time
    the last such compilation on this machine took (kept in the file ``record``), then how
    long it has run every ``every_s``, and at the end how long it took (recorded for the
    next notice). A load from numba's cache is shorter and says nothing."""
    done = threading.Event()
    t0 = time.perf_counter()

    def watch() -> None:
        if done.wait(quiet_s):
            return
        try:
            expected = float(record.read_text())
        except (OSError, ValueError):
            expected = FIRST_GUESS_S
        log.info(
            "compiling %s once (numba; later runs load it from the cache): about %.0f s",
            what,
            expected,
        )
        while not done.wait(every_s):
            log.info("  still compiling: %.0f s", time.perf_counter() - t0)

    watcher = threading.Thread(target=watch, name="compile-notice", daemon=True)
    watcher.start()
    try:
        yield
    finally:
        done.set()
        watcher.join()
        elapsed = time.perf_counter() - t0
        if elapsed > quiet_s:
            log.info("compiled %s in %.0f s", what, elapsed)
            with suppress(OSError):  # unwritten: the next notice guesses again
                record.write_text(f"{elapsed:.1f}\n")
