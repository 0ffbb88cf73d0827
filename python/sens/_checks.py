"""Argument checks of the sens package: Python values in, what sens._sens takes out.

Every refusal is a sens.InputError (a ValueError) naming the argument, what was given and what is
expected; finiteness and ranges are left to the engine, whose messages name the component (and, in
a batch, the row).
"""

from __future__ import annotations

import numbers
import os
from collections.abc import Mapping
from typing import NamedTuple

import numpy as np

from . import _sens


def refuse(message: str, kind: str = "invalid_input") -> _sens.InputError:
    """An InputError with the engine's `kind` attribute, to raise."""
    err = _sens.InputError(message)
    err.kind = kind
    return err


def _shape_text(shape) -> str:
    inner = ", ".join(str(s) for s in shape)
    return f"({inner},)" if len(shape) == 1 else f"({inner})"


def real_array(name: str, value, shape=None, note: str = "") -> np.ndarray:
    """`value` as a C-ordered float64 array of `shape` (None entries match any length).

    Accepts floats and integers (numpy arrays of any real dtype up to 64 bits, lists, tuples);
    refuses booleans, complex numbers, strings and objects that are not numbers, ragged lists, and
    a wrong shape (the message adds `note`, e.g. what the model's state is).
    """
    if value is None:
        raise refuse(f"{name} is required, but None was given")
    try:
        a = np.asarray(value)
    except (ValueError, TypeError) as e:
        raise refuse(f"{name} must be an array of real numbers, but it could not be read as one: {e}") from None
    kind = a.dtype.kind
    if kind == "O":
        try:
            a = a.astype(np.float64)
        except (ValueError, TypeError):
            first = f"; first element {a.flat[0]!r}" if a.size else ""
            raise refuse(f"{name} must hold real numbers, but it holds objects that are not numbers{first}") from None
        kind = "f"
    if kind == "b":
        raise refuse(f"{name} must hold real numbers, but booleans (dtype {a.dtype}) were given")
    if kind == "c":
        raise refuse(f"{name} must hold real numbers, but complex numbers (dtype {a.dtype}) were given")
    if kind not in "fiu":
        raise refuse(f"{name} must hold real numbers, but an array of dtype {a.dtype} was given")
    if kind == "f" and a.dtype.itemsize > 8:
        raise refuse(f"{name} has dtype {a.dtype}, which float64 cannot hold exactly; convert it with .astype(float)")
    if shape is not None:
        ok = a.ndim == len(shape) and all(want is None or want == got for want, got in zip(shape, a.shape))
        if not ok:
            want = _shape_text(["N" if s is None else s for s in shape])
            raise refuse(f"{name} must have shape {want}{note}, but has shape {_shape_text(a.shape)}")
    return np.ascontiguousarray(a, dtype=np.float64)


def real_scalar(name: str, value) -> float:
    """A real number (int, float, numpy scalar or 0-d array), as a float."""
    if isinstance(value, (bool, np.bool_)):
        raise refuse(f"{name} must be a real number, but a boolean was given")
    if isinstance(value, numbers.Real):
        return float(value)
    if isinstance(value, np.ndarray) and value.ndim == 0:
        return float(real_array(name, value, ()))
    raise refuse(f"{name} must be a real number, but {type(value).__name__} {value!r} was given")


def per_row(name: str, value, rows: int) -> np.ndarray:
    """A scalar, or one value per row: a float64 array of shape (rows,)."""
    if np.ndim(value) == 0:
        return np.full(rows, real_scalar(name, value))
    return real_array(name, value, (rows,))


def integer(name: str, value, minimum: int) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise refuse(f"{name} must be an integer, but {type(value).__name__} {value!r} was given")
    if value < minimum:
        raise refuse(f"{name} must be >= {minimum}, but {value} was given")
    return int(value)


def order(value) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral) or value not in (0, 1, 2):
        raise refuse(f"order must be 0 (state), 1 (+ STM) or 2 (+ STT), but {value!r} was given")
    return int(value)


def _plugin(kind: str, cls: type, cls_name: str, load, value):
    """A loaded plugin of `kind`, from a name, a path or an object of `cls` (sens.`cls_name`)."""
    if isinstance(value, cls):
        return value
    if isinstance(value, (str, os.PathLike)):
        return load(os.fspath(value))
    raise refuse(
        f"{kind} must be a plugin name, a path to a .so file or a sens.{cls_name}, but a {type(value).__name__} "
        "was given"
    )


def model(value) -> _sens.Model:
    """A loaded model, from a name, a path or a sens.Model."""
    return _plugin("model", _sens.Model, "Model", _sens.load_model, value)


def backend(value) -> _sens.Backend:
    """A loaded backend, from a name, a path or a sens.Backend."""
    return _plugin("backend", _sens.Backend, "Backend", _sens.load_backend, value)


def state_note(m: _sens.Model) -> str:
    """What a wrong shape's message adds about a state: the model's state names."""
    return f" (the state of model '{m.name}': {', '.join(m.state_names)})"


def options(value) -> dict[str, str]:
    """Backend options as the engine takes them, KEY=VALUE strings (numbers by their repr)."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise refuse(f"options must be a dict of KEY: VALUE, but a {type(value).__name__} was given")
    out = {}
    for k, v in value.items():
        if not isinstance(k, str) or not k:
            raise refuse(f"options: keys must be non-empty strings, but {k!r} was given")
        if isinstance(v, str):
            out[k] = v
        elif isinstance(v, (numbers.Integral, numbers.Real)) and not isinstance(v, (bool, np.bool_)):
            out[k] = repr(int(v)) if isinstance(v, numbers.Integral) else repr(float(v))
        else:
            raise refuse(f"options: the value of {k!r} must be a string or a number, but {v!r} was given")
    return out


def wrt(value) -> list[str]:
    if value is None:
        return []
    if isinstance(value, str):
        value = [value]
    names = list(value)
    for n in names:
        if not isinstance(n, str) or not n:
            raise refuse(f"wrt must name parameters (strings), but {n!r} was given")
    return names


def _param_index(m: _sens.Model, name: str) -> int:
    names = [p["name"] for p in m.params]
    if name not in names:
        known = ", ".join(names) if names else "none"
        raise refuse(f"model '{m.name}' has no parameter '{name}'; its parameters: {known}", "not_found")
    return names.index(name)


def params(m: _sens.Model, value, rows: int | None = None):
    """The parameter values, in the model's order: None (the defaults), a dict {name: value} over
    the defaults, or all of them as an array; rows: a batch, where each may also be one value per
    row. Returns None, (P,) or, for a batch, (rows, P)."""
    if value is None:
        return None
    specs = m.params
    count = len(specs)
    if isinstance(value, Mapping):
        defaults = [p["default"] for p in specs]
        if rows is None:
            out = np.array(defaults, dtype=np.float64)
            for k, v in value.items():
                out[_param_index(m, k)] = real_scalar(f"params[{k!r}]", v)
            return out
        out = np.tile(np.array(defaults, dtype=np.float64), (rows, 1))
        for k, v in value.items():
            out[:, _param_index(m, k)] = per_row(f"params[{k!r}]", v, rows)
        return out
    a = np.asarray(value) if not isinstance(value, np.ndarray) else value
    if rows is not None and a.ndim == 2:
        return real_array("params", a, (rows, count))
    a = real_array("params", a, (count,))
    return a if rows is None else np.tile(a, (rows, 1))


def controls(m: _sens.Model, value, rows: int | None = None):
    """The constant controls: None, (m,) or, for a batch, (m,) for every row or (rows, m)."""
    if value is None:
        return None
    dim = m.control_dim
    a = np.asarray(value) if not isinstance(value, np.ndarray) else value
    if dim == 0 and a.size > 0:
        raise refuse(f"model '{m.name}' has no controls, but controls of shape {_shape_text(a.shape)} were given")
    if rows is not None and a.ndim == 2:
        return real_array("controls", a, (rows, dim))
    a = real_array("controls", a, (dim,))
    return a if rows is None else np.tile(a, (rows, 1))


def times(value):
    """Output times: None, or a float64 array of shape (T,)."""
    return None if value is None else real_array("times", value, (None,))


def method_name(value) -> str:
    """The integration method's name (sens.methods(); the engine checks that it is one of them)."""
    if not isinstance(value, str):
        raise refuse(f"method must be a string, one of {', '.join(_sens.methods())}, but {value!r} was given")
    return value


class Problem(NamedTuple):
    """The checked arguments t0 to controls that every propagation entry point of sens._sens takes,
    in its order (so that a Problem can be passed as *problem)."""

    t0: float | np.ndarray
    tof: float | np.ndarray
    order: int
    rtol: float
    atol: float
    method: str
    max_steps: int | None
    params: np.ndarray | None
    controls: np.ndarray | None


def problem(m: _sens.Model, t0, tof, order_value, rtol, atol, method, max_steps, param_values, control_values, rows=None):
    """The arguments of one propagation (rows=None) or of a batch of `rows` states, checked in this
    order; in a batch t0, tof, the parameters and the controls may also be one per row."""
    if rows is None:
        t0, tof = real_scalar("t0", t0), real_scalar("tof", tof)
    else:
        t0, tof = per_row("t0", t0, rows), per_row("tof", tof, rows)
    return Problem(
        t0,
        tof,
        order(order_value),
        real_scalar("rtol", rtol),
        real_scalar("atol", atol),
        method_name(method),
        None if max_steps is None else integer("max_steps", max_steps, 1),
        params(m, param_values, rows),
        controls(m, control_values, rows),
    )
