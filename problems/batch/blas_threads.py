"""One BLAS thread per solving process: what every batch worker and the `gaitjump` command set before their first solve.

A module of its own, importing nothing, so that the command sets it without loading the executor's machinery
(`gaitjump --help` stays quick).
"""
from __future__ import annotations

import os

SINGLE_THREAD_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""Set in every worker process before its first solve (CasADi loads its OpenBLAS with the IPOPT plugin)."""


def use_one_blas_thread() -> None:
    """One BLAS thread for the solves of this process, unless the environment already says how many
    (`SINGLE_THREAD_ENV`); it takes effect when CasADi's IPOPT plugin loads OpenBLAS, at the first solver built.
    MUMPS's dense blocks are too small here for two threads to share: the default 16-interval jump took 49.6 s of
    CPU with OpenBLAS's default threads and 29.4 s with one, the same wall time on an idle machine and the same
    distance to 1e-9 m (docs/engine.md)."""
    for name, value in SINGLE_THREAD_ENV.items():
        os.environ.setdefault(name, value)
