# Type stubs of sens.ocp (docstrings in ocp.py).
from collections.abc import Mapping
from typing import Literal

from . import FloatArray, OptionValue

available: bool

class OcpSolution:
    problem: str
    status: str
    converged: bool
    nodes: int
    t0: float
    tf: float
    objective: float
    objective_name: str
    cost: float
    iterations: int
    cpu_seconds: float
    wall_seconds: float
    jacobian: str
    hessian: str
    state_names: list[str]
    control_names: list[str]
    tau: FloatArray
    t: FloatArray
    states: FloatArray
    controls: FloatArray
    costates: FloatArray
    discrepancy_mean: FloatArray
    discrepancy_max: FloatArray

__all__: list[str]

def solve(
    problem: Literal["shuttle", "orbit_raising"],
    nodes: int,
    *,
    heating_limit: bool = True,
    jacobian: Literal["dual", "cd3", "cd5", "cd7", "complex-step"] = "dual",
    hessian: Literal["exact", "lbfgs"] = "exact",
    ipopt: Mapping[str, OptionValue] | None = None,
    warm_start: OcpSolution | None = None,
    warm_start_multipliers: bool = True,
) -> OcpSolution: ...
