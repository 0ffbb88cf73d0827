# Type stubs of sens.distributed (docstrings in distributed.py).
from collections.abc import Mapping, Sequence
from typing import Any, Literal

import numpy.typing as npt

from . import BackendLike, BatchResult, ModelLike, OptionValue

__all__: list[str]

def propagate_batch(
    client: Any,
    model: ModelLike,
    backend: BackendLike,
    X0: npt.ArrayLike,
    tof: float | npt.ArrayLike,
    *,
    order: Literal[0, 1, 2] = 1,
    t0: float | npt.ArrayLike = 0.0,
    rtol: float = 1e-14,
    atol: float = 1e-14,
    method: str = "rk87",
    params: Mapping[str, float | npt.ArrayLike] | npt.ArrayLike | None = None,
    controls: npt.ArrayLike | None = None,
    wrt: str | Sequence[str] | None = None,
    times: npt.ArrayLike | None = None,
    options: Mapping[str, OptionValue] | None = None,
    max_steps: int | None = None,
    chunk: int | None = None,
    retries: int = 1,
    threads: int = 1,
) -> BatchResult: ...
