"""A model as four CasADi functions: the convention that fmus/c/casadi_model.c hosts.

docs/ARCHITECTURE.md, "CasADi model convention": ``p`` are the Real parameters of the table in
table order, ``u`` the inputs, ``y`` the outputs, ``x`` the state (not an FMU variable).
``check(p) -> code`` (0 ok, k -> ``check_messages[k-1]``), ``init(p, u) -> x0``,
``step(x, u, p, h) -> x_next`` for one step h <= ``max_step``, ``output(x, u, p) -> y``.
:meth:`CasadiModel.simulate` runs the same functions from Python with the host's sub-stepping:
it is the oracle of the FMU round trip.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import casadi as ca
import numpy as np

from components.variables import Variable


class ParameterError(ValueError):
    """Invalid model parameters, with every problem found (configuration error, before a run)."""

    def __init__(self, problems: Sequence[str]):
        self.problems = list(problems)
        super().__init__("; ".join(self.problems))


class InputError(ValueError):
    """An input trajectory the model cannot run with (found before the run)."""


@dataclass(frozen=True)
class SimulationResult:
    """Outputs at the communication points t_k = k h (k = 0..n) and the states there."""

    time: np.ndarray
    outputs: dict[str, np.ndarray]
    states: np.ndarray


def substeps(h: float, max_step: float) -> int:
    """Number of equal sub-steps the host takes for a communication step h (casadi_model.c)."""
    if max_step > 0.0 and h > max_step:
        return int(math.ceil(h / max_step - 1e-9))
    return 1


@dataclass(frozen=True)
class CasadiModel:
    """A model as CasADi functions plus the variable table that names their vectors."""

    name: str
    variables: tuple[Variable, ...]
    check: ca.Function
    init: ca.Function
    step: ca.Function
    output: ca.Function
    check_messages: tuple[str, ...]
    max_step: float
    #: rules(p) -> one flag per check message (1 ok, 0 violated): the whole list of problems.
    rules: ca.Function | None = field(default=None, compare=False)
    #: input_problems(p, u_rows) -> problems of an input trajectory (rows u at t_k), checked by
    #: :meth:`simulate` before the run.
    input_problems: Callable[[np.ndarray, np.ndarray], list[str]] | None = field(default=None, compare=False)

    @property
    def parameter_names(self) -> list[str]:
        return [v.name for v in self.variables if v.causality == "parameter" and v.type == "Real"]

    @property
    def input_names(self) -> list[str]:
        return [v.name for v in self.variables if v.causality == "input"]

    @property
    def output_names(self) -> list[str]:
        return [v.name for v in self.variables if v.causality == "output"]

    def _vector(self, names: list[str], values: Mapping[str, float], what: str) -> np.ndarray:
        starts = {v.name: v.start for v in self.variables}
        unknown = sorted(set(values) - set(names))
        if unknown:
            raise KeyError(f"{self.name}: unknown {what} {unknown}")
        return np.array([float(values.get(n, starts[n])) for n in names])

    def parameter_vector(self, params: Mapping[str, float] | None = None) -> np.ndarray:
        """p in table order: the table's start values overridden by ``params``."""
        return self._vector(self.parameter_names, params or {}, "parameters")

    def input_vector(self, inputs: Mapping[str, float] | None = None) -> np.ndarray:
        """u in table order: the table's start values overridden by ``inputs``."""
        return self._vector(self.input_names, inputs or {}, "inputs")

    def problems(self, params: Mapping[str, float] | None = None) -> list[str]:
        """Every violated parameter rule (empty when the parameters are valid)."""
        p = self.parameter_vector(params)
        if self.rules is not None:
            flags = np.asarray(self.rules(p)).ravel()
            return [msg for msg, ok in zip(self.check_messages, flags) if ok != 1.0]
        code = int(float(self.check(p)))
        return [self.check_messages[code - 1]] if code else []

    def validate(self, params: Mapping[str, float] | None = None) -> None:
        """Raise :class:`ParameterError` listing all problems of ``params``."""
        problems = self.problems(params)
        if problems:
            raise ParameterError([f"{self.name}: {m}" for m in problems])

    def simulate(
        self,
        params: Mapping[str, float] | None,
        inputs: Callable[[float], Mapping[str, float]] | Mapping[str, Sequence[float]] | None,
        t_stop: float,
        h: float,
        input_at: str = "start",
    ) -> SimulationResult:
        """Run the model from t = 0 to ``t_stop`` in communication steps ``h``.

        ``inputs`` is a function t -> {name: value} or a mapping name -> values at t_k = k h
        (n + 1 values); missing inputs keep their start values.  The inputs are held over each
        step, taken at its start (``input_at="start"``) or its end (``"end"``, what a
        Gauss-Seidel master hands on).  Each step is split into ``substeps(h, max_step)``
        equal steps, as the FMU host does.
        """
        if not (h > 0.0 and t_stop >= 0.0):
            raise ValueError(f"h: must be > 0 and t_stop >= 0, got h={h!r}, t_stop={t_stop!r}")
        if input_at not in ("start", "end"):
            raise ValueError(f"input_at: must be 'start' or 'end', got {input_at!r}")
        self.validate(params)
        p = self.parameter_vector(params)
        n = int(round(t_stop / h))
        time = h * np.arange(n + 1)
        u_all = self._input_matrix(inputs, time)
        if self.input_problems is not None:
            problems = self.input_problems(p, u_all)
            if problems:
                raise InputError(f"{self.name}: " + "; ".join(problems))
        m = substeps(h, self.max_step)
        hs = h / m
        x = np.asarray(self.init(p, u_all[0])).ravel()
        states = np.empty((n + 1, x.size))
        ys = np.empty((n + 1, len(self.output_names)))
        states[0] = x
        ys[0] = np.asarray(self.output(x, u_all[0], p)).ravel()
        for k in range(n):
            u = u_all[k] if input_at == "start" else u_all[k + 1]
            for _ in range(m):
                x = np.asarray(self.step(x, u, p, hs)).ravel()
            states[k + 1] = x
            ys[k + 1] = np.asarray(self.output(x, u, p)).ravel()
        outputs = {name: ys[:, j] for j, name in enumerate(self.output_names)}
        return SimulationResult(time, outputs, states)

    def _input_matrix(self, inputs, time: np.ndarray) -> np.ndarray:
        names = self.input_names
        if inputs is None:
            return np.tile(self.input_vector(), (time.size, 1))
        if callable(inputs):
            return np.array([self.input_vector(inputs(float(t))) for t in time])
        unknown = sorted(set(inputs) - set(names))
        if unknown:
            raise KeyError(f"{self.name}: unknown inputs {unknown}")
        u = np.tile(self.input_vector(), (time.size, 1))
        for j, name in enumerate(names):
            if name in inputs:
                values = np.asarray(inputs[name], dtype=float)
                if values.shape != time.shape:
                    raise InputError(f"{name}: needs {time.size} values (t = 0..t_stop), got shape {values.shape}")
                u[:, j] = values
        return u


def first_violation(flags: Sequence[ca.SX]) -> ca.SX:
    """Index (1-based) of the first rule whose flag is false, 0 when all hold (for ``check``)."""
    code = ca.SX(0)
    for k in range(len(flags), 0, -1):
        code = ca.if_else(flags[k - 1], code, k)
    return code


__all__ = ["CasadiModel", "SimulationResult", "ParameterError", "InputError", "substeps", "first_violation"]
