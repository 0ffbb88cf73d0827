# Type stubs of the sens package (docs/python.md). The docstrings are in sens/__init__.py and
# sens/_results.py.
from collections.abc import Mapping, Sequence
from os import PathLike
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from . import distributed as distributed
from . import ocp as ocp

__version__: str
abi_version: int
__all__: list[str]

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
Order = Literal[0, 1, 2]
Status = Literal["success", "step-size underflow", "too many steps", "non-finite", "cancelled"]
OptionValue = str | int | float

class InputError(ValueError):
    """Bad input; kind: "invalid_input", "not_found", "plugin" or "unsupported"."""

    kind: str

class EngineError(RuntimeError):
    """A numerical failure, a device error or a cancellation; kind: "integration", "device",
    "cancelled". From propagate: status, t_end and the partial result too."""

    kind: str
    status: Status
    t_end: float
    result: Result

class Model:
    name: str
    spec: str
    path: str
    description: str
    build_info: str
    state_dim: int
    control_dim: int
    state_names: list[str]
    state_units: list[str]
    control_names: list[str]
    control_units: list[str]
    params: list[dict[str, Any]]
    layout: Literal["generic", "cartesian_mu"]
    parameter_derivatives: bool
    output_names: list[str]

class Backend:
    name: str
    spec: str
    path: str
    description: str
    build_info: str
    orders: list[int]
    exact: bool
    options: list[dict[str, str]]
    parameters: bool
    times: bool
    def computes(self, order: int) -> bool: ...

ModelLike = str | PathLike[str] | Model
BackendLike = str | PathLike[str] | Backend

class Output:
    t: float
    xf: FloatArray
    stm: FloatArray | None
    stt: FloatArray | None
    dxf_du: FloatArray | None
    dxf_dp: FloatArray | None
    d2xf_dz2: FloatArray | None

class Result:
    model: str
    backend: str
    x0: FloatArray
    order: int
    status: Status
    message: str
    t_end: float
    t0: float
    tf: float
    n: int
    m: int
    q: int
    wrt: list[str]
    xf: FloatArray
    stm: FloatArray | None
    stt: FloatArray | None
    dxf_du: FloatArray | None
    dxf_dp: FloatArray | None
    d2xf_dz2: FloatArray | None
    outputs: list[Output]
    steps: int
    rejected_steps: int
    rhs_evaluations: int
    seconds: float
    diagnostics: list[str]
    mesh_t: FloatArray | None
    mesh_h: FloatArray | None
    @property
    def ok(self) -> bool: ...
    def to_dict(self) -> dict[str, Any]: ...

class BatchResult:
    model: str
    backend: str
    x0: FloatArray
    order: int
    n: int
    m: int
    q: int
    wrt: list[str]
    xf: FloatArray
    stm: FloatArray | None
    stt: FloatArray | None
    dxf_du: FloatArray | None
    dxf_dp: FloatArray | None
    d2xf_dz2: FloatArray | None
    status: npt.NDArray[np.str_]
    message: npt.NDArray[np.str_]
    diagnostics: list[list[str]]
    t_end: FloatArray
    t0: FloatArray
    tf: FloatArray
    steps: npt.NDArray[np.int64]
    rejected_steps: npt.NDArray[np.int64]
    rhs_evaluations: npt.NDArray[np.int64]
    seconds: FloatArray
    outputs: dict[str, FloatArray] | None
    wall_seconds: float
    @property
    def ok(self) -> npt.NDArray[np.bool_]: ...
    @property
    def failed(self) -> npt.NDArray[np.intp]: ...
    def __len__(self) -> int: ...
    def __getitem__(self, i: int) -> Result: ...
    @classmethod
    def concatenate(cls, parts: list[BatchResult]) -> BatchResult: ...

class Uncertainty:
    model: str
    backend: str
    sampler: str | None
    order: int
    x0: FloatArray
    covariance: FloatArray
    nominal: Result
    first_mean: FloatArray
    first_covariance: FloatArray
    second_mean: FloatArray | None
    second_covariance: FloatArray | None
    monte_carlo_mean: FloatArray | None
    monte_carlo_covariance: FloatArray | None
    samples: int
    failed: int
    samples_xf: FloatArray | None

class Validation:
    model: str
    order: int
    tolerance: float
    rows: list[dict[str, Any]]
    reference: str | None
    reference_index: int | None
    passed: bool
    def __getitem__(self, backend: str) -> dict[str, Any]: ...
    def __bool__(self) -> bool: ...
    def table(self) -> str: ...

def load_model(name_or_path: str | PathLike[str]) -> Model: ...
def build_model(
    header: str | PathLike[str],
    *,
    name: str | None = None,
    type: str | None = None,
    rebuild: bool = False,
    jobs: int | None = None,
    cmake: str | None = None,
    generator: str | None = None,
) -> Model: ...
def load_backend(name_or_path: str | PathLike[str]) -> Backend: ...
def methods() -> list[str]: ...
def plugins() -> dict[str, Any]: ...
def elements_to_cartesian(
    a: float, e: float, i: float, raan: float, argp: float, nu: float, *, mu: float, degrees: bool = True
) -> FloatArray: ...
def propagate(
    model: ModelLike,
    backend: BackendLike,
    x0: ArrayLike,
    tof: float,
    *,
    order: Order = 1,
    t0: float = 0.0,
    rtol: float = 1e-14,
    atol: float = 1e-14,
    method: str = "rk87",
    params: Mapping[str, float] | ArrayLike | None = None,
    controls: ArrayLike | None = None,
    wrt: str | Sequence[str] | None = None,
    times: ArrayLike | None = None,
    options: Mapping[str, OptionValue] | None = None,
    max_steps: int | None = None,
    check: bool = True,
    record_mesh: bool = False,
) -> Result: ...
def propagate_batch(
    model: ModelLike,
    backend: BackendLike,
    X0: ArrayLike,
    tof: float | ArrayLike,
    *,
    order: Order = 1,
    t0: float | ArrayLike = 0.0,
    rtol: float = 1e-14,
    atol: float = 1e-14,
    method: str = "rk87",
    params: Mapping[str, float | ArrayLike] | ArrayLike | None = None,
    controls: ArrayLike | None = None,
    wrt: str | Sequence[str] | None = None,
    times: ArrayLike | None = None,
    options: Mapping[str, OptionValue] | None = None,
    max_steps: int | None = None,
    threads: int = 0,
) -> BatchResult: ...
def uncertainty(
    model: ModelLike,
    backend: BackendLike,
    x0: ArrayLike,
    tof: float,
    covariance: ArrayLike,
    *,
    order: Literal[1, 2] = 2,
    t0: float = 0.0,
    rtol: float = 1e-14,
    atol: float = 1e-14,
    method: str = "rk87",
    params: Mapping[str, float] | ArrayLike | None = None,
    controls: ArrayLike | None = None,
    options: Mapping[str, OptionValue] | None = None,
    max_steps: int | None = None,
    monte_carlo: int = 0,
    seed: int = 1,
    threads: int = 0,
    sampler: BackendLike | None = None,
    keep_samples: bool = True,
) -> Uncertainty: ...
def validate(
    model: ModelLike,
    backends: Literal["all"] | BackendLike | Sequence[BackendLike],
    x0: ArrayLike,
    tof: float,
    *,
    order: Literal[1, 2] = 1,
    t0: float = 0.0,
    rtol: float = 1e-14,
    atol: float = 1e-14,
    method: str = "rk87",
    params: Mapping[str, float] | ArrayLike | None = None,
    controls: ArrayLike | None = None,
    options: Mapping[str, OptionValue] | None = None,
    max_steps: int | None = None,
    tolerance: float = 1e-12,
) -> Validation: ...
