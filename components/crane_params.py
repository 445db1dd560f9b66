"""Named parameter sets of the stacker crane (DESIGN 8.2), as data with a name.

Each value carries its source: "paper" for what Yu, Zhang and Fottner (2025) state, "A: ..."
for an assumption of this project (the paper refers the remaining crane data to Yu & Fottner
2024, which is not at hand).  A study picks a set by name and overrides fields of it
(after PyBaMM's ``ParameterValues("Chen2020")``).
"""

from __future__ import annotations

import math
from typing import Mapping, NamedTuple


class ParameterValue(NamedTuple):
    """One parameter value in SI units and where it comes from."""

    value: float
    source: str


class Bounds(NamedTuple):
    """The interval a parameter's value must lie in; None: unbounded on that side."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    def __contains__(self, value: float) -> bool:
        above = self.low is None or (value > self.low if self.low_open else value >= self.low)
        below = self.high is None or (value < self.high if self.high_open else value <= self.high)
        return above and below and math.isfinite(value)

    def text(self) -> str:
        """The rule as the crane model's messages say it: "must be > 0", "must lie in [0, 1)"."""
        if self.low is not None and self.high is not None:
            return (f"must lie in {'(' if self.low_open else '['}{self.low:g}, "
                    f"{self.high:g}{')' if self.high_open else ']'}")
        if self.low is not None:
            return f"must be {'>' if self.low_open else '>='} {self.low:g}"
        if self.high is not None:
            return f"must be {'<' if self.high_open else '<='} {self.high:g}"
        return "any finite value"


POSITIVE = Bounds(0.0, low_open=True)
NON_NEGATIVE = Bounds(0.0)
ANY = Bounds()


class ParameterInfo(NamedTuple):
    """What a crane parameter is, whichever set gives its value: its unit (as the FMU's variable
    table writes it, "" dimensionless), its meaning, the bounds the crane model checks it
    against (DESIGN 8.2), what the bounds' message calls it, and a rule relating it to another
    parameter that the model checks too."""

    unit: str
    description: str
    bounds: Bounds = ANY
    kind: str = ""
    relation: str = ""

    def rule(self, name: str) -> str:
        """The bounds' message of the crane model, e.g. "m_mast must be > 0 (a mass)"."""
        return f"{name} {self.bounds.text()}{f' ({self.kind})' if self.kind else ''}"


#: Every parameter of the crane model (components.crane): unit, meaning and valid values.  The
#: crane FMU's variable table and its parameter check are made from this table.
PARAMETERS: dict[str, ParameterInfo] = {
    "m_traverse": ParameterInfo("kg", "mass of the bottom traverse with drives and wheels", POSITIVE, "a mass"),
    "m_mast": ParameterInfo("kg", "mass of the mast (uniform beam)", POSITIVE, "a mass"),
    "m_top": ParameterInfo("kg", "mass of the top traverse (tip mass of the mast)", POSITIVE, "a mass"),
    "m_carriage": ParameterInfo("kg", "mass of the lift carriage without payload", POSITIVE, "a mass"),
    "L_mast": ParameterInfo("m", "mast length from the clamp to the top traverse", POSITIVE, "a length"),
    "EI_mast": ParameterInfo("N.m2", "bending stiffness of the mast in the plane of travel", POSITIVE,
                             "a bending stiffness"),
    "zeta_mast": ParameterInfo("", "modal damping ratio of the mast", Bounds(0.0, 1.0, high_open=True),
                               "a damping ratio"),
    "h_base": ParameterInfo("m", "height of the mast clamp above the rail top", NON_NEGATIVE, "a height above the rail"),
    "h_traverse": ParameterInfo("m", "height of the bottom traverse's centre of gravity above the rail top",
                                NON_NEGATIVE, "a height above the rail"),
    "x_mast": ParameterInfo("m", "position of the mast axis from the middle of the wheelbase, + towards the front wheel",
                            relation="|x_mast| < wheelbase/2"),
    "x_traverse": ParameterInfo("m", "position of the bottom traverse's centre of gravity from the middle of the wheelbase",
                                relation="|x_traverse| < wheelbase/2"),
    "wheelbase": ParameterInfo("m", "distance between front and rear wheel (guide rollers at the same stations)",
                               POSITIVE, "a length"),
    "z_carriage_max": ParameterInfo("m", "highest carriage position above the clamp (end stop; z_ref is clamped to 0..this)",
                                    POSITIVE, "a length", "z_carriage_max <= L_mast"),
    "R0": ParameterInfo("m", "nominal wheel radius (the drive's speed scaling and the creep coefficients' start values)",
                        POSITIVE, "a length"),
    "c_roll": ParameterInfo("", "rolling resistance coefficient (resisting torque c_roll N r per wheel)", NON_NEGATIVE,
                            "a resistance coefficient"),
    "mu": ParameterInfo("", "wheel-rail friction coefficient the traction control assumes", POSITIVE, "a friction limit"),
    "k_guide": ParameterInfo("N/m", "stiffness of one guide roller on the rail head", POSITIVE, "a stiffness"),
    "guide_clearance": ParameterInfo("m", "lateral clearance of the guide rollers on each side", POSITIVE,
                                     "a clearance limit"),
    "v_eps": ParameterInfo("m/s", "regularisation speed of the creepages and the resisting torques at standstill",
                           POSITIVE, "a regularisation speed"),
    "irr_rms": ParameterInfo("m", "rms of the lateral rail irregularity (alignment)", NON_NEGATIVE, "an rms"),
    "irr_wavelength_min": ParameterInfo("m", "shortest wavelength of the lateral rail irregularity", POSITIVE, "a length"),
    "irr_wavelength_max": ParameterInfo("m", "longest wavelength of the lateral rail irregularity",
                                        relation="irr_wavelength_max >= irr_wavelength_min"),
    "irr_seed": ParameterInfo("", "seed of the irregularity's phases"),
    "J_wheel": ParameterInfo("kg.m2", "moment of inertia of one wheel about its axle", POSITIVE, "a moment of inertia"),
    "J_motor": ParameterInfo("kg.m2", "moment of inertia of the motor rotor, brake and coupling (motor side)",
                             NON_NEGATIVE, "a moment of inertia"),
    "gear_ratio": ParameterInfo("", "gear ratio i = motor speed / front wheel speed", POSITIVE, "a gear ratio"),
    "gear_efficiency": ParameterInfo("", "gearbox efficiency eta (loss (1 - eta) i |T_motor| against the rotation)",
                                     Bounds(0.0, 1.0, low_open=True)),
    "T_motor_max": ParameterInfo("N.m", "torque limit of the motor and converter", POSITIVE, "a torque limit"),
    "speed_gain": ParameterInfo("N.m.s/rad", "gain K_p of the motor speed controller (motor torque per motor speed error)",
                                POSITIVE, "a controller gain"),
    "speed_reset_time": ParameterInfo("s", "reset (integral) time T_I of the motor speed controller", POSITIVE,
                                      "a reset time"),
    "position_gain": ParameterInfo("1/s", "gain k_x of the position loop: speed reference v_ref + k_x (x_ref - x)",
                                   NON_NEGATIVE, "a loop gain"),
    "traction_control": ParameterInfo("", "traction control: motor torque limited to this share of mu N_front R0 / "
                                          "(i eta); 0 = off", Bounds(0.0, 2.0), "a share of mu N R0; 0 = off"),
    "mu_bearing": ParameterInfo("", "friction coefficient of the wheel bearings (torque mu_bearing N d_bearing / 2)",
                                NON_NEGATIVE, "a friction coefficient"),
    "d_bearing": ParameterInfo("m", "bore diameter of the wheel bearings", NON_NEGATIVE, "a diameter"),
}


PAPER_CRANE: dict[str, ParameterValue] = {
    "m_traverse": ParameterValue(4000.0, "A: bottom traverse mass (DESIGN 8.2)"),
    "m_mast": ParameterValue(6000.0, "A: mast mass (DESIGN 8.2)"),
    "m_top": ParameterValue(400.0, "A: top traverse mass (DESIGN 8.2)"),
    "m_carriage": ParameterValue(1500.0, "A: lift carriage mass without payload (DESIGN 8.2)"),
    "L_mast": ParameterValue(30.0, "paper: mast height 30 m"),
    "EI_mast": ParameterValue(1.0e9, "A: mast bending stiffness, first mode about 1 Hz (DESIGN 8.2)"),
    "zeta_mast": ParameterValue(0.02, "A: modal damping ratio of a welded steel mast"),
    "h_base": ParameterValue(0.5, "A: height of the mast clamp above the rail top"),
    "h_traverse": ParameterValue(0.4, "A: height of the bottom traverse's centre of gravity above the rail top"),
    "x_mast": ParameterValue(0.0, "A: mast axis at the middle of the wheelbase (equal static wheel loads, DESIGN 8.2)"),
    "x_traverse": ParameterValue(0.0, "A: bottom traverse centre of gravity at the middle of the wheelbase"),
    "wheelbase": ParameterValue(4.0, "A: wheelbase (DESIGN 8.2)"),
    "z_carriage_max": ParameterValue(28.0, "A: highest carriage position = rack height 28 m (DESIGN 8.2)"),
    "R0": ParameterValue(0.25, "paper: wheel diameter 500 mm"),
    "c_roll": ParameterValue(0.002, "A: rolling resistance coefficient of a steel wheel with bearings on a steel rail"),
    "mu": ParameterValue(0.2, "paper: wheel-rail friction coefficient 0.2"),
    "k_guide": ParameterValue(5.0e6, "A: guide roller stiffness (DESIGN 8.2)"),
    "guide_clearance": ParameterValue(2.0e-3, "A: guide roller clearance +-2 mm (DESIGN 8.2)"),
    "v_eps": ParameterValue(0.01, "A: regularisation speed of the creepage at standstill"),
    "irr_rms": ParameterValue(0.5e-3, "A: lateral rail irregularity 0.5 mm rms (DESIGN 8.2)"),
    "irr_wavelength_min": ParameterValue(3.0, "A: shortest irregularity wavelength (DESIGN 8.2)"),
    "irr_wavelength_max": ParameterValue(30.0, "A: longest irregularity wavelength (DESIGN 8.2)"),
    "irr_seed": ParameterValue(1.0, "A: seed of the irregularity phases"),
    # travel drive of the front wheel (DESIGN 5.4): a frequency-converter-fed 4-pole motor
    "J_wheel": ParameterValue(4.0, "A: solid steel wheel 500 mm x 80 mm with hub, 0.5 m R^2 of 125 kg"),
    "J_motor": ParameterValue(0.3, "A: rotor, brake and coupling of a 30 kW 4-pole motor (catalogue range 0.2-0.4 kg m2)"),
    "gear_ratio": ParameterValue(10.0, "A: motor at 1530 rpm for the 4 m/s travel speed on the 500 mm wheel"),
    "gear_efficiency": ParameterValue(0.95, "A: two-stage helical-bevel gearbox"),
    "T_motor_max": ParameterValue(350.0, "A: converter torque limit, 180 % of the 195 N m rated torque of a 30 kW 4-pole motor"),
    "speed_gain": ParameterValue(95.0, "A: speed controller gain at the motor, crossover 10 rad/s on the reflected crane inertia"),
    "speed_reset_time": ParameterValue(0.4, "A: speed controller reset time, 4 / crossover"),
    "position_gain": ParameterValue(1.0, "A: position loop gain (laser positioning), a tenth of the speed loop's crossover"),
    "traction_control": ParameterValue(0.0, "A: traction control off (share of mu N R the torque is limited to; 0 = off)"),
    "mu_bearing": ParameterValue(0.0018, "A: spherical roller bearings, friction coefficient 0.0018 of the SKF general catalogue (2018)"),
    "d_bearing": ParameterValue(0.12, "A: bearing bore of a 500 mm crane wheel block"),
}

#: Wheel material for the nominal creep coefficients (start values of f11, f22).
WHEEL_MATERIAL = {
    "E": ParameterValue(2.1e11, "paper: 42CrMo4, E 210 GPa"),
    "nu": ParameterValue(0.3, "paper: 42CrMo4, nu 0.3"),
}

#: Tread geometry of the rimless wheel (contact and wear FMUs, the study's [wheel]).
WHEEL_GEOMETRY = {
    "tread_width": ParameterValue(0.060, "A: width of the rimless tread"),
    "rail_offset": ParameterValue(0.030, "A: rail centre line on the tread; the paper's maximum wear sits at 30 mm"),
}

PARAMETER_SETS: dict[str, dict[str, ParameterValue]] = {"paper_crane": PAPER_CRANE}

#: The wheel's defaults shared by crane, contact and wear (DESIGN 8.4), each written once above.
R0 = PAPER_CRANE["R0"].value
FRICTION = PAPER_CRANE["mu"].value
TREAD_WIDTH = WHEEL_GEOMETRY["tread_width"].value
RAIL_OFFSET = WHEEL_GEOMETRY["rail_offset"].value
YOUNGS_MODULUS = WHEEL_MATERIAL["E"].value
POISSON_RATIO = WHEEL_MATERIAL["nu"].value


def resolve_parameters(name: str = "paper_crane", overrides: Mapping[str, float] | None = None) -> dict[str, float]:
    """Values of the named set with ``overrides`` applied; unknown set or field names are rejected."""
    if name not in PARAMETER_SETS:
        raise KeyError(f"parameter set {name!r}: unknown, known sets are {sorted(PARAMETER_SETS)}")
    base = PARAMETER_SETS[name]
    overrides = dict(overrides or {})
    unknown = sorted(set(overrides) - set(base))
    if unknown:
        raise KeyError(f"parameter set {name!r}: unknown parameters {unknown}, known are {sorted(base)}")
    values = {key: float(entry.value) for key, entry in base.items()}
    for key, value in overrides.items():
        values[key] = float(value)
    return values


__all__ = ["ParameterValue", "Bounds", "ParameterInfo", "PARAMETERS", "PAPER_CRANE", "WHEEL_MATERIAL", "WHEEL_GEOMETRY", "PARAMETER_SETS", "resolve_parameters",
           "R0", "FRICTION", "TREAD_WIDTH", "RAIL_OFFSET", "YOUNGS_MODULUS", "POISSON_RATIO"]
