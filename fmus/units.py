"""SI units used by the variable tables, with their base-unit exponents (FMI 2.0, section 2.2.2).

Every unit a table names must be here: the build refuses an unknown unit rather than write a
modelDescription.xml whose UnitDefinitions miss it.
"""

from __future__ import annotations

import re

_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
_DERIVED = {
    "N": {"kg": 1, "m": 1, "s": -2},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "W": {"kg": 1, "m": 2, "s": -3},
    "J": {"kg": 1, "m": 2, "s": -2},
    "Hz": {"s": -1},
}


def _factor(token: str) -> dict[str, int]:
    m = re.fullmatch(r"([A-Za-z]+)(-?\d+)?", token)
    if not m:
        raise KeyError(token)
    sym, power = m.group(1), int(m.group(2) or 1)
    if sym in _BASE:
        return {sym: power}
    if sym in _DERIVED:
        return {k: v * power for k, v in _DERIVED[sym].items()}
    raise KeyError(token)


def base_exponents(unit: str) -> dict[str, int]:
    """Exponents of the SI base units of ``unit`` written as ``N.m``, ``m/s2``, ``1/m``, ``kg.m2``.

    >>> base_exponents("m/s2")
    {'m': 1, 's': -2}
    """
    if not unit:
        return {}
    num, _, den = unit.partition("/")
    out: dict[str, int] = {}
    for sign, part in ((1, num), (-1, den)):
        for token in filter(None, part.split(".")):
            if token == "1":
                continue
            try:
                factor = _factor(token)
            except KeyError:
                raise ValueError(f"unknown unit {unit!r} (token {token!r})") from None
            for k, v in factor.items():
                out[k] = out.get(k, 0) + sign * v
    return {k: v for k, v in out.items() if v}
