"""Connections to a Dask cluster, for the parts that can run on one (optional extra).

The sweep (:mod:`granhydro.sweep.run`) and the Couette DSMC's lock-step replicas
(:func:`granhydro.dsmc.couette.run_replicas`) accept a scheduler address or a
``dask.distributed.Client``; this module imports Dask only when one is asked for and says
which extra to install when it is missing.
"""

from __future__ import annotations

from types import ModuleType
from typing import Any

from .errors import GranhydroError, ParameterError

#: extra that brings dask.distributed (pyproject.toml)
DASK_EXTRA = 'pip install "granhydro[sweep]"'
#: seconds to wait for a Dask scheduler given by address
DASK_CONNECT_TIMEOUT = "20s"


def dask_distributed(purpose: str = "DSMC replicas on a Dask scheduler") -> ModuleType:
    """The ``dask.distributed`` module, or a :class:`GranhydroError` saying that ``purpose``
    needs it and naming the extra to install (:data:`DASK_EXTRA`)."""
    try:
        import dask.distributed as distributed
    except ImportError:
        raise GranhydroError(f"{purpose} needs Dask: {DASK_EXTRA}") from None
    return distributed


def dask_client(scheduler: str | Any, purpose: str = "DSMC replicas on a Dask scheduler"
                ) -> tuple[Any, bool]:
    """A ``dask.distributed.Client`` for ``scheduler`` and whether the caller opened it.

    Parameters
    ----------
    scheduler : str or dask.distributed.Client
        A scheduler address (``"tcp://host:port"``): a new client is connected to it (not
        made the default client; waits at most :data:`DASK_CONNECT_TIMEOUT`), which the
        caller closes.  A client: used as it is, and left open.
    purpose : str
        What needs Dask, for the error messages.

    Returns
    -------
    client : dask.distributed.Client
    opened : bool
        ``True`` if the client was opened here (the caller closes it).

    Raises
    ------
    GranhydroError
        Dask is not installed (the message names :data:`DASK_EXTRA`), or the scheduler
        cannot be reached.
    ParameterError
        ``scheduler`` is neither an address nor a client.
    """
    distributed = dask_distributed(purpose)
    check_scheduler(scheduler)
    if isinstance(scheduler, distributed.Client):
        return scheduler, False
    try:
        return distributed.Client(scheduler, timeout=DASK_CONNECT_TIMEOUT,
                                  set_as_default=False), True
    except OSError as exc:
        raise GranhydroError(f"cannot reach the Dask scheduler {scheduler}: {exc}") from None


def check_scheduler(scheduler: str | Any) -> None:
    """Raise :class:`ParameterError` unless ``scheduler`` is a non-empty string or a
    ``dask.distributed.Client`` (Dask is imported only for a value that is not a string)."""
    if isinstance(scheduler, str):
        ok = bool(scheduler.strip())
    else:
        ok = isinstance(scheduler, dask_distributed().Client)
    if not ok:
        raise ParameterError("scheduler must be a Dask scheduler address (\"tcp://host:port\") "
                             f"or a dask.distributed.Client, got {scheduler!r}")
