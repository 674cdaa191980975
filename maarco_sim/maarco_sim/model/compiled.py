"""Numba's njit with the options every batch kernel uses, typed as the function it compiles.

The kernels (maarco_sim.model.batch_kernel, maarco_twin.batch_kernel) are cached on disk beside
their modules (__pycache__), compiled once per machine and Python; they release the GIL and
divide by zero as numpy does (inf or nan, caught by the non-finite checks), never raising.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba

Function = TypeVar("Function", bound=Callable[..., Any])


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


# Numba's own thread pool for the parallel kernels, not GNU OpenMP's: a Ctrl-C during a fit with
# OpenMP's pool crashed the process now and then (SIGSEGV in the kernel), and a fork after its
# threads ran aborts. The workqueue pool takes one parallel call at a time: a Dask worker that runs
# the kernels runs one thread (docs/sweeps.md).
numba.config.THREADING_LAYER = "workqueue"  # type: ignore[attr-defined]
