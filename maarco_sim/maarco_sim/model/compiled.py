"""Numba's njit with the options every kernel uses, typed as the function it compiles.

The kernels (maarco_sim.model.batch_kernel, maarco_twin.batch_kernel) are cached on disk, compiled
once per machine and Python; they release the GIL and divide by zero as numpy does (inf or nan,
caught by the non-finite checks), never raising. Numba checks a cached function against its own
file only, so a kernel that inlines the vehicle's (maarco_twin's closed loop) would keep running
the old vehicle after an edit: the cache directory is therefore named by a digest of the vehicle
kernel's source and this file, and every kernel compiles afresh when those change.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

import numba

Function = TypeVar("Function", bound=Callable[..., Any])


def _cache_dir() -> Path:
    """~/.cache/maarco/numba-<digest of the vehicle kernel, ground_layout and this file>
    (XDG_CACHE_HOME honoured),
    or under the temporary folder where that cannot be written (a read-only home)."""
    here = Path(__file__)
    digest = hashlib.sha256()
    for source in (here, here.with_name("batch_kernel.py"), here.with_name("ground_layout.py")):
        digest.update(source.read_bytes())
    name = f"numba-{digest.hexdigest()[:16]}"
    user = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "maarco"
    for root in (user, Path(tempfile.gettempdir()) / f"maarco-{os.getuid()}"):
        try:
            (root / name).mkdir(parents=True, exist_ok=True)
        except OSError:
            continue
        if os.access(root / name, os.W_OK):
            return root / name
    raise OSError(f"no writable folder for Numba's cache ({user}, {tempfile.gettempdir()}): set NUMBA_CACHE_DIR")


if "NUMBA_CACHE_DIR" not in os.environ:  # a user's own choice stands
    numba.config.CACHE_DIR = str(_cache_dir())  # type: ignore[attr-defined]


class Columns:
    """A kernel's table columns declared in order, each with its width: `M = column()`, `ADDED =
    column(6)`, then `COUNT = column.count`; the offsets follow from the widths, not typed by hand."""

    def __init__(self) -> None:
        self.count = 0  # the columns declared so far

    def __call__(self, width: int = 1) -> int:
        """The offset of the next block of `width` columns."""
        offset = self.count
        self.count += width
        return offset


def compiled(inline: bool = False, parallel: bool = False) -> Callable[[Function], Function]:
    """numba.njit(cache, nogil, numpy's error model); `inline` into the callers (the per-vehicle
    pieces), `parallel` for the functions that share columns out over threads (numba.prange)."""

    def wrap(function: Function) -> Function:
        jit = numba.njit(
            cache=True, nogil=True, error_model="numpy", inline="always" if inline else "never", parallel=parallel
        )
        return cast(Function, jit(function))

    return wrap


def compile_in_turn(warm_up: Callable[[], None]) -> None:
    """Run `warm_up` (calls that compile kernels into the on-disk cache, or load them from it)
    holding the cache's lock file, so that processes starting at once take turns: the first
    compiles, the later ones load what it compiled rather than each compiling the same kernel at
    once. The lock is the cache's own (its folder is named by the kernels' digest): a checkout of
    other kernels compiling beside this one does not hold this one up."""
    lock = Path(numba.config.CACHE_DIR) / "compile.lock"  # type: ignore[attr-defined]
    with lock.open("w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        warm_up()


# Numba's own thread pool for the parallel kernels, not GNU OpenMP's: a Ctrl-C during a fit with
# OpenMP's pool crashed the process now and then (SIGSEGV in the kernel), and a fork after its
# threads ran aborts. The workqueue pool takes one parallel call at a time: a Dask worker that runs
# the kernels runs one thread (docs/sweeps.md).
numba.config.THREADING_LAYER = "workqueue"  # type: ignore[attr-defined]
