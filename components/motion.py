"""Motion references of a stacker crane over FEM 9.851 work cycles (DESIGN 4).

A run is ``n_cycles`` consecutive work cycles ``first_cycle .. first_cycle + n_cycles - 1``.
Every cycle starts and ends at standstill at the I/O point, so a cycle depends only on the
parameters and its absolute index: a run cut into chunks gives the same cycles as one long run.

A cycle is a list of stops.  At a stop the crane stands still for one load handling (one pick
or one drop of one unit load, ``t_handling`` each); between stops travel and hoist move at the
same time, each on its own jerk-limited 7-segment profile, and the move ends when both have
arrived.  The load transfer counts as complete at the end of its handling time (the fork has
carried the load fully onto or off the carriage), so ``m_payload`` steps there.

Itineraries (``+`` pick, ``-`` drop, Q0..Q3 the cycle's rack positions):

- single (mode 1), one storage: I/O ``+``, Q0 ``-``, back to I/O empty; 2 handlings, 2 moves.
- double (mode 2), FEM 9.851 double cycle: I/O ``+``, Q0 ``-`` (store), travel empty, Q1 ``+``
  (retrieve), I/O ``-``; 4 handlings, 3 moves.
- quadruple (mode 4), two load handling devices: I/O ``+ +``, Q0 ``-``, Q1 ``-`` (two
  storages), Q2 ``+``, Q3 ``+`` (two retrievals), I/O ``- -``; 8 handlings, 5 moves, up to two
  loads (2 m_load) on the carriage.

Rack positions (placement 0, FEM 9.851 reference points P1 = (L/5, 2H/3), P2 = (2L/3, H/5)):
single cycles alternate Q0 = P1 (even cycle index) and Q0 = P2 (odd), so that two cycles give
FEM 9.851's single-cycle mean of both points; double cycles use Q0 = P1, Q1 = P2; quadruple
cycles visit the FEM pair twice, storing outwards and retrieving on the way back
(Q0..Q3 = P1, P2, P2, P1), the retrieval bin next to the storage bin counting as the same
point (that move has zero length).  Placement 1 draws every Q uniformly from the
``n_bins_x x n_bins_z`` bin centres of the rack face with :func:`cycle_random_stream`.
Placement 2 takes them from a duty log (``log_moves``, :func:`encode_log`): row
``cycle % rows`` gives the cycle's Q0..Q(mode-1) and its unit load, so the cycles follow the log
in order and repeat it.

Coordinates: x along the rack from 0 to ``rack_length``, z up from 0 to ``rack_height``; the
I/O point may lie outside the rack.  Times of a schedule count from the start of the run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Iterator

import numpy as np

from components.variables import EVENT_TOLERANCE, Variable, table

# ---- parameters -------------------------------------------------------------------------------

_INT32_MAX = 2**31 - 1

#: Constants the C kernel reads from cw_vars.h (``CW_CONST_<name>``; fmus.registry).
C_CONSTANTS = {"EVENT_TOLERANCE": EVENT_TOLERANCE}


def _real(default: float, unit: str, description: str):
    return field(default=default, metadata={"type": "Real", "unit": unit, "description": description})


def _integer(default: int, description: str):
    return field(default=default, metadata={"type": "Integer", "unit": "", "description": description})


def _string(default: str, description: str):
    return field(default=default, metadata={"type": "String", "unit": "", "description": description})


class MotionParameterError(ValueError):
    """Invalid motion parameters; ``problems`` lists every field with its reason."""

    def __init__(self, problems: list[str]):
        self.problems = problems
        super().__init__("invalid motion parameters: " + "; ".join(problems))


@dataclass(frozen=True)
class MotionParameters:
    """The motion FMU's parameters (names as DESIGN 3.2, defaults DESIGN 8.3).

    Raises :class:`MotionParameterError` naming every bad field at once.
    """

    mode: int = _integer(2, "work cycle: 1 single, 2 double, 4 quadruple (FEM 9.851)")
    placement: int = _integer(0, "rack positions: 0 FEM 9.851 points P1, P2; 1 uniform random bins; 2 the "
                                 "cycles of a duty log, in order and repeated")
    seed: int = _integer(0, "seed of the random bins (placement 1)")
    first_cycle: int = _integer(0, "absolute index of the first work cycle of this run")
    n_cycles: int = _integer(1, "number of work cycles of this run")
    n_bins_x: int = _integer(60, "rack bins along the travel (placement 1)")
    n_bins_z: int = _integer(20, "rack bins along the height (placement 1)")
    rack_length: float = _real(80.0, "m", "rack length L")
    rack_height: float = _real(28.0, "m", "rack height H")
    io_x: float = _real(0.0, "m", "travel position of the I/O point")
    io_z: float = _real(0.0, "m", "hoist position of the I/O point")
    v_travel: float = _real(4.0, "m/s", "travel velocity limit")
    a_travel: float = _real(0.5, "m/s2", "travel acceleration limit")
    j_travel: float = _real(1.0, "m/s3", "travel jerk limit")
    v_hoist: float = _real(1.5, "m/s", "hoist velocity limit")
    a_hoist: float = _real(0.8, "m/s2", "hoist acceleration limit")
    j_hoist: float = _real(2.0, "m/s3", "hoist jerk limit")
    t_handling: float = _real(8.0, "s", "load handling time per pick or drop of one load")
    m_load: float = _real(2000.0, "kg", "mass of one unit load")
    log_moves: str = _string("", "placement 2: the duty log, one cycle after the other separated by ';', each the "
                                 "cycle's mode rack positions x, z (m) and its unit load (kg), separated by ','")

    def __post_init__(self) -> None:
        problems: list[str] = []
        for f in fields(self):
            value = getattr(self, f.name)
            if f.metadata["type"] == "String":
                if not isinstance(value, str):
                    problems.append(f"{f.name}: must be a string, got {value!r}")
            elif f.metadata["type"] == "Integer":
                if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                    problems.append(f"{f.name}: must be an integer, got {value!r}")
                elif not -_INT32_MAX - 1 <= value <= _INT32_MAX:
                    problems.append(f"{f.name}: must fit a 32-bit FMI Integer, got {value}")
                else:
                    object.__setattr__(self, f.name, int(value))
            elif isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                problems.append(f"{f.name}: must be a number, got {value!r}")
            elif not math.isfinite(value):
                problems.append(f"{f.name}: must be finite, got {value}")
            else:
                object.__setattr__(self, f.name, float(value))
        if not problems:
            problems = self._range_problems()
        if problems:
            raise MotionParameterError(problems)

    @property
    def log_rows(self) -> tuple[tuple[float, ...], ...]:
        """The duty log's cycles (placement 2): per row the mode positions x, z (m), then the unit
        load (kg); empty for the other placements."""
        return self.__dict__.get("_log_rows", ())

    def _range_problems(self) -> list[str]:
        problems = []
        if self.mode not in (1, 2, 4):
            problems.append(f"mode: must be 1 (single), 2 (double) or 4 (quadruple), got {self.mode}")
        if self.placement not in (0, 1, 2):
            problems.append(f"placement: must be 0 (FEM points), 1 (random bins) or 2 (duty log), got {self.placement}")
        if self.first_cycle < 0:
            problems.append(f"first_cycle: must not be negative, got {self.first_cycle}")
        if self.n_cycles < 1:
            problems.append(f"n_cycles: must be at least 1, got {self.n_cycles}")
        elif self.first_cycle + self.n_cycles > _INT32_MAX:
            problems.append(f"n_cycles: first_cycle + n_cycles must fit a 32-bit Integer, got {self.first_cycle + self.n_cycles}")
        for name in ("n_bins_x", "n_bins_z"):
            if getattr(self, name) < 1:
                problems.append(f"{name}: must be at least 1, got {getattr(self, name)}")
        for name in ("rack_length", "rack_height", "v_travel", "a_travel", "j_travel", "v_hoist", "a_hoist", "j_hoist"):
            if getattr(self, name) <= 0.0:
                problems.append(f"{name}: must be positive, got {getattr(self, name)}")
        for name in ("t_handling", "m_load"):
            if getattr(self, name) < 0.0:
                problems.append(f"{name}: must not be negative, got {getattr(self, name)}")
        if self.placement == 2 and self.mode in (1, 2, 4) and not problems:
            try:
                rows = decode_log(self.log_moves, self.mode)
            except ValueError as e:
                problems.append(f"log_moves: {e}")
            else:
                problems += [f"log_moves: {p}" for p in self._log_range_problems(rows)]
                object.__setattr__(self, "_log_rows", rows)
        return problems

    def _log_range_problems(self, rows) -> list[str]:
        """The duty log's positions on the rack face (0 <= x <= L, 0 <= z <= H) and its loads >= 0."""
        problems = []
        for n, row in enumerate(rows):
            for k in range(self.mode):
                x, z = row[2 * k], row[2 * k + 1]
                if not (0.0 <= x <= self.rack_length and 0.0 <= z <= self.rack_height):
                    problems.append(f"cycle {n} of the log: position {k} (x, z) = ({x:g}, {z:g}) m lies outside the "
                                    f"rack (0..{self.rack_length:g} m, 0..{self.rack_height:g} m)")
            if row[-1] < 0.0:
                problems.append(f"cycle {n} of the log: the unit load {row[-1]:g} kg is negative")
        return problems[:10] + ([f"and {len(problems) - 10} more"] if len(problems) > 10 else [])


def encode_log(rows) -> str:
    """The duty log as the motion FMU's ``log_moves`` String: rows joined by ';', their numbers by
    ',', each the shortest text that reads back as the same double (so the C kernel's strtod
    gets the Python's positions bit for bit)."""
    return ";".join(",".join(repr(float(v)) for v in row) for row in rows)


def decode_log(text: str, mode: int) -> tuple[tuple[float, ...], ...]:
    """The rows of ``log_moves``: each 2 mode + 1 finite numbers; ValueError says which is bad."""
    if not text:
        raise ValueError("placement 2 (duty log) needs at least one cycle, got an empty log")
    rows = []
    width = 2 * mode + 1
    for n, row in enumerate(text.split(";")):
        items = row.split(",")
        if len(items) != width:
            raise ValueError(f"cycle {n} of the log has {len(items)} numbers, a mode {mode} cycle {width} "
                             f"({mode} positions x, z and the unit load)")
        try:
            values = tuple(float(v) for v in items)
        except ValueError:
            raise ValueError(f"cycle {n} of the log: {row!r} is not {width} numbers") from None
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"cycle {n} of the log: {row!r} is not finite")
        rows.append(values)
    return tuple(rows)


#: The motion FMU's variables: the parameters of :class:`MotionParameters` in field order, then
#: the references it publishes (no inputs, so no output depends on one).
VARIABLES = table(
    *(
        Variable(
            f.name,
            "parameter",
            f.metadata["type"],
            unit=f.metadata["unit"],
            start=f.default,
            description=f.metadata["description"],
        )
        for f in fields(MotionParameters)
    ),
    Variable("x_ref", "output", unit="m", description="travel position", depends_on=()),
    Variable("v_ref", "output", unit="m/s", description="travel velocity", depends_on=()),
    Variable("a_ref", "output", unit="m/s2", description="travel acceleration", depends_on=()),
    Variable("z_ref", "output", unit="m", description="lift carriage height", depends_on=()),
    Variable("vz_ref", "output", unit="m/s", description="hoist velocity", depends_on=()),
    Variable("az_ref", "output", unit="m/s2", description="hoist acceleration", depends_on=()),
    Variable("m_payload", "output", unit="kg", description="mass of the loads on the carriage", depends_on=()),
    Variable("cycle", "output", "Integer", description="absolute index of the current work cycle (first_cycle + n_cycles after the last)", depends_on=()),
    Variable("done", "output", "Boolean", description="the last cycle is over; the crane stands at I/O", depends_on=()),
)

# ---- jerk-limited 7-segment profile -----------------------------------------------------------


@dataclass(frozen=True)
class SCurve:
    """Rest-to-rest move over ``distance`` with jerk, acceleration and velocity limits.

    Seven segments: jerk +j, 0, -j (accelerate to the peak velocity), cruise, -j, 0, +j.  The
    profile is point-symmetric about its middle; it is evaluated from the nearer end, so it
    starts and arrives exactly.  Biagiotti & Melchiorri 2008, "Trajectory Planning for
    Automatic Machines and Robots", section 3.4 (double-S trajectory, zero boundary velocity).
    """

    distance: float  # m
    jerk: float  # m/s3, the limit j
    t_jerk: float  # s, each of the four jerk segments
    t_accel: float  # s, each of the two constant-acceleration segments
    t_cruise: float  # s, the constant-velocity segment

    @property
    def peak_acceleration(self) -> float:
        return self.jerk * self.t_jerk

    @property
    def peak_velocity(self) -> float:
        return self.peak_acceleration * (self.t_jerk + self.t_accel)

    @property
    def segment_durations(self) -> tuple[float, ...]:
        tj, ta = self.t_jerk, self.t_accel
        return (tj, ta, tj, self.t_cruise, tj, ta, tj)

    @property
    def duration(self) -> float:
        return 4.0 * self.t_jerk + 2.0 * self.t_accel + self.t_cruise

    def evaluate(self, tau) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Distance covered, velocity and acceleration at time ``tau`` after the start."""
        tau = np.asarray(tau, dtype=float)
        return _axis_state(tau, 0.0, self.distance, 1.0, self.jerk, self.t_jerk, self.t_accel, self.t_cruise)


def s_curve(distance: float, v_max: float, a_max: float, j_max: float) -> SCurve:
    """Time-optimal 7-segment profile for ``distance`` >= 0 m within the limits, in closed form.

    Cases (Biagiotti & Melchiorri 2008, section 3.4, zero boundary velocities): v and a are
    reached (cruise); a is reached but not v; v but not a (when v j < a^2); neither.  A zero
    distance takes zero time.
    """
    for name, value in (("v_max", v_max), ("a_max", a_max), ("j_max", j_max)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"s_curve: {name} must be positive and finite, got {value}")
    if not (math.isfinite(distance) and distance >= 0.0):
        raise ValueError(f"s_curve: distance must be finite and not negative, got {distance}")
    d, v, a, j = distance, v_max, a_max, j_max
    if v * j >= a * a:
        t_jerk = a / j
        t_accel = v / a - a / j
        if d < v * (v / a + a / j):
            if d >= 2.0 * a * a * a / (j * j):
                t_accel = max(0.5 * (math.sqrt(t_jerk * t_jerk + 4.0 * d / a) - 3.0 * t_jerk), 0.0)
            else:
                t_jerk = math.cbrt(d / (2.0 * j))
                t_accel = 0.0
    else:
        t_jerk = math.sqrt(v / j)
        t_accel = 0.0
        if d < 2.0 * v * t_jerk:
            t_jerk = math.cbrt(d / (2.0 * j))
    _, v_peak, s_half = _half_profile_knots(j, t_jerk, t_accel)
    t_cruise = max((d - 2.0 * s_half) / v_peak, 0.0) if v_peak > 0.0 else 0.0
    return SCurve(float(d), float(j), t_jerk, t_accel, t_cruise)


def _half_profile_knots(jerk, t_jerk, t_accel):
    """Velocity and distance at the ends of segments 1-3 (the accelerating half), as tuples."""
    a_peak = jerk * t_jerk
    v1 = 0.5 * a_peak * t_jerk
    s1 = a_peak * t_jerk * t_jerk / 6.0
    v2 = v1 + a_peak * t_accel
    s2 = s1 + v1 * t_accel + 0.5 * a_peak * t_accel * t_accel
    v3 = v2 + v1
    s3 = s2 + v2 * t_jerk + a_peak * t_jerk * t_jerk / 3.0
    return (v1, s1, v2, s2), v3, s3


def _accelerating_half(tau, jerk, t_jerk, t_accel):
    """Distance, velocity, acceleration of segments 1-4 at ``tau`` (arrays broadcast)."""
    (v1, s1, v2, s2), v3, s3 = _half_profile_knots(jerk, t_jerk, t_accel)
    a_peak = jerk * t_jerk
    t2 = t_jerk + t_accel
    t3 = t2 + t_jerk
    u1 = tau
    u2 = tau - t_jerk
    u3 = tau - t2
    u4 = tau - t3
    in1, in2, in3 = tau < t_jerk, tau < t2, tau < t3
    s = np.where(in1, jerk * u1 * u1 * u1 / 6.0,
        np.where(in2, s1 + v1 * u2 + 0.5 * a_peak * u2 * u2,
        np.where(in3, s2 + v2 * u3 + 0.5 * a_peak * u3 * u3 - jerk * u3 * u3 * u3 / 6.0,
                 s3 + v3 * u4)))  # fmt: skip
    v = np.where(in1, 0.5 * jerk * u1 * u1,
        np.where(in2, v1 + a_peak * u2,
        np.where(in3, v2 + a_peak * u3 - 0.5 * jerk * u3 * u3, v3)))  # fmt: skip
    a = np.where(in1, jerk * u1, np.where(in2, a_peak, np.where(in3, a_peak - jerk * u3, 0.0)))
    return s, v, a


def _axis_state(tau, origin, target, direction, jerk, t_jerk, t_accel, t_cruise):
    """Position, velocity and acceleration of S-curve moves at ``tau`` (arrays broadcast).

    The decelerating half is the mirror image of the accelerating one, counted back from the
    target: x(tau) = target - direction * s_half(T - tau).  Before the start the axis rests at
    ``origin``, from ``T`` on at ``target`` exactly.
    """
    duration = 4.0 * t_jerk + 2.0 * t_accel + t_cruise
    tau = np.clip(tau, 0.0, duration)
    decelerating = tau > 0.5 * duration
    s_half, v, a_half = _accelerating_half(np.where(decelerating, duration - tau, tau), jerk, t_jerk, t_accel)
    x = np.where(decelerating, target - direction * s_half, origin + direction * s_half)
    a = np.where(decelerating, -a_half, a_half)
    arrived = tau >= duration
    return np.where(arrived, target, x), np.where(arrived, 0.0, direction * v), np.where(arrived, 0.0, direction * a)


# ---- rack positions ---------------------------------------------------------------------------

_MASK64 = (1 << 64) - 1
_GOLDEN_GAMMA = 0x9E3779B97F4A7C15


def _mix64(z: int) -> int:
    """SplitMix64 output function (Steele, Lea & Flood 2014): a bijection on 64-bit words."""
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
    return z ^ (z >> 31)


def cycle_random_stream(seed: int, cycle: int) -> Iterator[int]:
    """The 64-bit random words of one cycle: SplitMix64 started at mix64(mix64(seed) ^ cycle).

    Seed and cycle are taken as two's-complement 64-bit words.  The C kernel implements the same
    words bit for bit; they depend only on (seed, cycle), never on the cycles before.
    """
    state = _mix64(_mix64(seed & _MASK64) ^ (cycle & _MASK64))
    while True:
        state = (state + _GOLDEN_GAMMA) & _MASK64
        yield _mix64(state)


def fem_points(p: MotionParameters) -> tuple[tuple[float, float], tuple[float, float]]:
    """FEM 9.851 reference points P1 = (L/5, 2H/3) and P2 = (2L/3, H/5), in m."""
    return (p.rack_length / 5.0, 2.0 * p.rack_height / 3.0), (2.0 * p.rack_length / 3.0, p.rack_height / 5.0)


def rack_positions(p: MotionParameters, cycle: int) -> list[tuple[float, float]]:
    """The ``mode`` rack positions (x, z) in m that cycle ``cycle`` visits, in visiting order.

    Placement 1: bin (i, k) with i = word % n_bins_x, k = word % n_bins_z from consecutive
    words of :func:`cycle_random_stream` (x then z for each position; the modulo bias is below
    n / 2**64), at the bin centre ((i + 1/2) L / n_bins_x, (k + 1/2) H / n_bins_z).  Placement
    2: the positions of the log's row ``cycle % rows``.
    """
    if p.placement == 2:
        row = p.log_rows[cycle % len(p.log_rows)]
        return [(row[2 * k], row[2 * k + 1]) for k in range(p.mode)]
    if p.placement == 0:
        p1, p2 = fem_points(p)
        return {1: [p1 if cycle % 2 == 0 else p2], 2: [p1, p2], 4: [p1, p2, p2, p1]}[p.mode]
    words = cycle_random_stream(p.seed, cycle)
    positions = []
    for _ in range(p.mode):
        i = next(words) % p.n_bins_x
        k = next(words) % p.n_bins_z
        positions.append(((i + 0.5) * p.rack_length / p.n_bins_x, (k + 0.5) * p.rack_height / p.n_bins_z))
    return positions


def unit_load(p: MotionParameters, cycle: int) -> float:
    """Mass of one unit load in cycle ``cycle``, kg: ``m_load``, or the log row's (placement 2)."""
    return p.log_rows[cycle % len(p.log_rows)][-1] if p.placement == 2 else p.m_load


def itinerary(p: MotionParameters, cycle: int) -> list[tuple[float, float, tuple[int, ...]]]:
    """Stops (x, z, handlings) of one cycle, from I/O to I/O; a handling is +1 pick or -1 drop."""
    io = (p.io_x, p.io_z)
    q = rack_positions(p, cycle)
    if p.mode == 1:
        plan = [(io, (+1,)), (q[0], (-1,)), (io, ())]
    elif p.mode == 2:
        plan = [(io, (+1,)), (q[0], (-1,)), (q[1], (+1,)), (io, (-1,))]
    else:
        plan = [(io, (+1, +1)), (q[0], (-1,)), (q[1], (-1,)), (q[2], (+1,)), (q[3], (+1,)), (io, (-1, -1))]
    return [(x, z, handlings) for (x, z), handlings in plan]


# ---- schedule ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class AxisMove:
    """One axis from ``origin`` to ``target`` (m) on an S-curve over |target - origin|."""

    origin: float
    target: float
    profile: SCurve

    @property
    def direction(self) -> float:
        return float(np.sign(self.target - self.origin))


@dataclass(frozen=True)
class Phase:
    """A move between stops or one load handling at standstill, with a constant payload."""

    kind: str  # "move" or "handling"
    cycle: int
    start: float  # s from the start of the run
    duration: float  # s
    payload: float  # kg on the carriage during the phase
    travel: AxisMove
    hoist: AxisMove


def _axis_move(origin: float, target: float, v: float, a: float, j: float) -> AxisMove:
    return AxisMove(origin, target, s_curve(abs(target - origin), v, a, j))


def cycle_phases(p: MotionParameters, cycle: int) -> list[tuple[str, float, float, AxisMove, AxisMove]]:
    """Phases (kind, duration s, payload kg, travel, hoist) of one cycle, in order."""
    phases = []
    loads = 0
    m_load = unit_load(p, cycle)
    stops = itinerary(p, cycle)
    for n, (x, z, handlings) in enumerate(stops):
        if n > 0:
            x0, z0, _ = stops[n - 1]
            travel = _axis_move(x0, x, p.v_travel, p.a_travel, p.j_travel)
            hoist = _axis_move(z0, z, p.v_hoist, p.a_hoist, p.j_hoist)
            duration = max(travel.profile.duration, hoist.profile.duration)
            phases.append(("move", duration, loads * m_load, travel, hoist))
        standing_x = _axis_move(x, x, p.v_travel, p.a_travel, p.j_travel)
        standing_z = _axis_move(z, z, p.v_hoist, p.a_hoist, p.j_hoist)
        for change in handlings:
            phases.append(("handling", p.t_handling, loads * m_load, standing_x, standing_z))
            loads += change
    return phases


def cycle_duration(p: MotionParameters, cycle: int) -> float:
    """Duration of work cycle ``cycle`` in s: its moves plus its handling times."""
    return math.fsum(duration for _, duration, *_ in cycle_phases(p, cycle))


_OUTPUTS = ("x_ref", "v_ref", "a_ref", "z_ref", "vz_ref", "az_ref", "m_payload", "cycle", "done")


class Schedule:
    """All phases of a run with their start times; evaluates the references in closed form."""

    def __init__(self, params: MotionParameters):
        self.params = params
        phases: list[Phase] = []
        start = 0.0
        cycle_starts = []
        for cycle in range(params.first_cycle, params.first_cycle + params.n_cycles):
            cycle_starts.append(start)
            for kind, duration, payload, travel, hoist in cycle_phases(params, cycle):
                phases.append(Phase(kind, cycle, start, duration, payload, travel, hoist))
                start = start + duration
        cycle_starts.append(start)
        self.phases: tuple[Phase, ...] = tuple(phases)
        #: Start of every cycle of the run and, last, the end of the run (s).
        self.cycle_starts = np.array(cycle_starts)
        self._starts = np.array([ph.start for ph in phases] + [start])
        self._payload = np.array([ph.payload for ph in phases])
        self._cycle = np.array([ph.cycle for ph in phases], dtype=np.int64)
        self._axes = {name: self._axis_arrays([getattr(ph, name) for ph in phases]) for name in ("travel", "hoist")}

    @staticmethod
    def _axis_arrays(moves: list[AxisMove]) -> dict[str, np.ndarray]:
        keys = ("jerk", "t_jerk", "t_accel", "t_cruise")
        out = {k: np.array([getattr(m.profile, k) for m in moves]) for k in keys}
        out["origin"] = np.array([m.origin for m in moves])
        out["target"] = np.array([m.target for m in moves])
        out["direction"] = np.array([m.direction for m in moves])
        return out

    @property
    def duration(self) -> float:
        """Total time of the run's ``n_cycles`` cycles (s): the stop time of a run."""
        return float(self._starts[-1])

    def evaluate(self, t, step: float = 0.0) -> dict[str, np.ndarray]:
        """The FMU's outputs at times ``t`` (s from the start of the run), vectorised over ``t``,
        reached by steps of ``step`` s (0: no step, as at initialization).

        Phase k holds on [start_k - e, start_k+1 - e) with e = EVENT_TOLERANCE * step, and
        from its start on (tau >= 0); before 0 the crane waits at I/O for its first pick, from
        ``duration`` - e on it stands at I/O with ``done`` set and ``cycle`` =
        first_cycle + n_cycles.
        """
        t = np.asarray(t, dtype=float)
        if np.isnan(t).any():
            raise ValueError("Schedule.evaluate: t contains NaN")
        n = len(self.phases)
        reached = t + EVENT_TOLERANCE * step
        k = np.clip(np.searchsorted(self._starts, reached, side="right") - 1, 0, n - 1)
        tau = np.maximum(t - self._starts[k], 0.0)
        out = {}
        for axis, (pos, vel, acc) in (("travel", ("x_ref", "v_ref", "a_ref")), ("hoist", ("z_ref", "vz_ref", "az_ref"))):
            m = {key: value[k] for key, value in self._axes[axis].items()}
            out[pos], out[vel], out[acc] = _axis_state(
                tau, m["origin"], m["target"], m["direction"], m["jerk"], m["t_jerk"], m["t_accel"], m["t_cruise"]
            )
        out["m_payload"] = self._payload[k]
        out["cycle"] = self._cycle[k]
        done = reached >= self.duration
        out["done"] = done
        if done.any():
            p = self.params
            out["x_ref"] = np.where(done, p.io_x, out["x_ref"])
            out["z_ref"] = np.where(done, p.io_z, out["z_ref"])
            for name in ("v_ref", "a_ref", "vz_ref", "az_ref", "m_payload"):
                out[name] = np.where(done, 0.0, out[name])
            out["cycle"] = np.where(done, p.first_cycle + p.n_cycles, out["cycle"])
        return out


def schedule(params: MotionParameters | None = None, **overrides) -> Schedule:
    """The schedule of a run: ``schedule(MotionParameters(...))`` or ``schedule(mode=4, ...)``."""
    if params is None:
        params = MotionParameters(**overrides)
    elif overrides:
        raise TypeError("schedule: give either MotionParameters or keyword overrides, not both")
    return Schedule(params)
