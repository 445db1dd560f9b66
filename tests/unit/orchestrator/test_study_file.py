"""Study files (issue 5, part 6): a bad file is refused with ONE ConfigError listing every
problem with its place (``[section] field: reason``) before anything runs or is written; a good
one resolves to the FMU parameters the runner hands on, defaults filled in and enum strings mapped."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from components.crane_params import PAPER_CRANE
from components.motion import MotionParameters
from components.variables import STRIPS_PER_PATCH, TREAD_POINTS
from orchestrator.engine.errors import ConfigError
from orchestrator.runner import WheelState, chunk_specs
from orchestrator.study import RUNNER_MOTION, load_study, parse_study

ROOT = Path(__file__).resolve().parents[3]


def _problems(tmp_path: Path, text: str) -> list[str]:
    """Problems of a study file written to tmp_path; asserts that no output folder appears."""
    out = tmp_path / "out"
    path = tmp_path / "study.toml"
    head = f'[study]\noutput = "{out}"'
    path.write_text(text.replace("[study]", head, 1) if "[study]" in text else f"{text}\n{head}\n")
    with pytest.raises(ConfigError) as info:
        load_study(path)
    assert not out.exists()
    assert str(path) in str(info.value)
    return info.value.problems


def _has(problems: list[str], place: str, *words: str) -> bool:
    return any(p.startswith(place) and all(w in p for w in words) for p in problems)


# ---- each kind of problem, named with its place ------------------------------------------------

BAD = {
    "unknown section": ("[wheels]\nR0 = 0.3\n", "[wheels]", ("unknown section",)),
    "unknown key in [study]": ("[study]\ncycles = 3\n", "[study] cycles", ("Extra inputs",)),
    "unknown key in [wheel]": ("[wheel]\nradius = 0.3\n", "[wheel] radius", ("Extra inputs",)),
    "unknown key in [contact]": ("[contact]\nyoung = 2e11\n", "[contact] young", ("Extra inputs",)),
    "unknown key in [wear]": ("[wear]\nk5 = 1e-3\n", "[wear] k5", ("Extra inputs",)),
    "unknown crane parameter": ("[crane]\nmast_mass = 6000.0\n", "[crane] mast_mass", ("unknown crane parameter",)),
    "unknown motion parameter": ("[motion]\nspeed = 4.0\n", "[motion] speed", ("unknown motion parameter",)),
    "unknown parameter set": ('[crane]\nparameter_set = "big_crane"\n', "[crane] parameter_set", ("'big_crane'", "paper_crane")),
    "wrong type in [study]": ('[study]\niterations = "many"\n', "[study] iterations", ("integer", "'many'")),
    "wrong type in [wear]": ("[wear]\nsigma = [1, 2]\n", "[wear] sigma", ("number",)),
    "sigma neither a number nor measured": ('[wear]\nsigma = "measure"\n', "[wear] sigma",
                                           ("valid number", "'measured'", "'measure'")),
    "negative sigma": ("[wear]\nsigma = -1e-3\n", "[wear] sigma", ("greater than or equal to 0",)),
    "wrong type in [crane]": ('[crane]\nEI_mast = "stiff"\n', "[crane] EI_mast", ("must be a number",)),
    "wrong type in [motion]": ("[motion]\nseed = 1.5\n", "[motion] seed", ("integer", "1.5")),
    "range in [study]": ("[study]\nstep = 0.0\n", "[study] step", ("greater than 0",)),
    "step above the crane's sub-step": ("[study]\nstep = 0.01\n", "[study] step",
                                        ("at most the crane's sub-step of 0.005 s", "holds the motion references",
                                         "(got 0.01)")),
    "range in [wheel]": ("[wheel]\nfriction = 1.5\n", "[wheel] friction", ("less than or equal to 1",)),
    "range in [contact]": ("[contact]\nnu = 0.7\n", "[contact] nu", ("0.5", "0.7")),
    "range in [crane]": ("[crane]\nm_mast = -10.0\n", "[crane] m_mast", ("must be > 0",)),
    "range in [motion]": ("[motion]\nv_travel = -4.0\n", "[motion] v_travel", ("positive",)),
    "bad mode string": ('[motion]\nmode = "triple"\n', "[motion] mode", ("'triple'", "single", "double", "quadruple")),
    "bad mode number": ("[motion]\nmode = 3\n", "[motion] mode", ("1 (single)", "got 3")),
    "bad placement": ('[motion]\nplacement = "grid"\n', "[motion] placement", ("'grid'", "fem", "random")),
    "bad wear method": ('[wear]\nmethod = "simpack"\n', "[wear] method", ("'paper'", "'strip'")),
    "bad amplification": ('[wear]\namplification = "cubic"\n', "[wear] amplification", ("'gaussian'",)),
    "bad profile_update": ('[study]\nprofile_update = "maybe"\n', "[study] profile_update", ("'both'", "'maybe'")),
    "rail_offset beyond the tread": ("[wheel]\nrail_offset = 0.070\n", "[wheel] rail_offset", ("beyond the tread",)),
    "more chunks than cycles": ("[study]\ncycles_per_iteration = 2\nchunks = 4\n", "[study] chunks", ("4 chunks", "2 cycles")),
    "too many strips": (f"[contact]\nn_strips = {STRIPS_PER_PATCH + 1}\n", "[contact] n_strips", (f"at most {STRIPS_PER_PATCH}",)),
    "stage bounds not increasing": ("[study]\nstage_bounds = [0.0, 7e4, 3e4]\n", "[study] stage_bounds", ("increasing",)),
    "runner-owned motion field": ("[motion]\nn_cycles = 5\n", "[motion] n_cycles", ("set by the study runner",)),
    "wheel field under [crane]": ("[crane]\nR0 = 0.3\n", "[crane] R0", ("[wheel]",)),
    "section not a table": ("crane = 3\n", "[crane]", ("must be a table",)),
}


@pytest.mark.parametrize("kind", sorted(BAD))
def test_each_problem_is_named_with_its_place(kind, tmp_path):
    text, place, words = BAD[kind]
    problems = _problems(tmp_path, text)
    assert len(problems) == 1, problems
    assert _has(problems, place, *words), problems


def test_every_problem_of_a_file_comes_in_one_error(tmp_path):
    """One error with them all, also where a section has several problems (the cross-field
    check of rail_offset runs beside an unknown key of the same section)."""
    text = """
[study]
iterations = 0
chunks = 5
cycles_per_iteration = 2
colour = "red"

[crane]
parameter_set = "paper_crane"
m_mast = -1.0
zeta_mast = 2.0
wings = 2

[motion]
mode = "triple"
seed = 1.5
v_travel = -1.0

[wheel]
rail_offset = 0.07
flange = true

[contact]
nu = 0.7

[wear]
method = "simpack"
sigma = -1e-3

[extras]
x = 1
"""
    problems = _problems(tmp_path, text)
    expected = [
        ("[extras]", "unknown section"), ("[study] iterations", "greater than or equal to 1"),
        ("[study] colour", "Extra inputs"), ("[study] chunks", "5 chunks"),
        ("[crane] m_mast", "must be > 0"), ("[crane] zeta_mast", "damping ratio"), ("[crane] wings", "unknown"),
        ("[motion] mode", "'triple'"), ("[motion] seed", "integer"), ("[motion] v_travel", "positive"),
        ("[wheel] flange", "Extra inputs"), ("[wheel] rail_offset", "beyond the tread"),
        ("[contact] nu", "0.5"), ("[wear] method", "'strip'"), ("[wear] sigma", "greater than or equal to 0"),
    ]
    for place, word in expected:
        assert _has(problems, place, word), (place, problems)
    assert len(problems) == len(expected), problems


def test_a_step_up_to_the_crane_sub_step_is_taken():
    """5 ms (the crane's MAX_STEP, DESIGN 5.7) and below are fine; 5.001 ms is refused."""
    assert parse_study({"study": {"step": 0.005}}).study.step == 0.005
    assert parse_study({"study": {"step": 0.001}}).study.step == 0.001
    with pytest.raises(ConfigError, match=r"\[study\] step: must be at most the crane's sub-step"):
        parse_study({"study": {"step": 0.005001}})


def test_a_missing_file_and_bad_toml_are_config_errors(tmp_path):
    with pytest.raises(ConfigError, match="no study file"):
        load_study(tmp_path / "nowhere.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[study\niterations = 2\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_study(bad)


def test_a_range_error_does_not_hide_a_cross_field_check_on_other_fields(tmp_path):
    """tread_width invalid: the rail_offset check that needs it is skipped, not guessed."""
    problems = _problems(tmp_path, "[wheel]\ntread_width = -0.06\nrail_offset = 0.07\n")
    assert problems == [p for p in problems if p.startswith("[wheel] tread_width")] and len(problems) == 1


# ---- the resolved configuration ----------------------------------------------------------------


def test_defaults_are_filled_in():
    s = parse_study({})
    r = s.resolved()
    assert r["study"]["step"] == 0.005 and r["study"]["cycles_per_iteration"] == 100 and r["study"]["chunks"] == 1
    assert r["wheel"] == {"R0": 0.25, "tread_width": 0.060, "rail_offset": 0.030, "friction": 0.2}
    assert r["wear"]["method"] == "paper" and r["wear"]["amplification"] == "normal" and r["wear"]["N_amp"] == 100
    assert r["crane"]["parameter_set"] == "paper_crane"
    for key, value in PAPER_CRANE.items():
        assert r["crane"][key] == value.value
    defaults = MotionParameters()
    # the runner's own fields left out: a study without a duty log records no log_moves
    assert r["motion"] == {k: getattr(defaults, k) for k in MotionParameters.__dataclass_fields__ if k not in RUNNER_MOTION}


@pytest.mark.parametrize("mode, code", [("single", 1), ("double", 2), ("quadruple", 4), (4, 4)])
def test_mode_strings_map_to_the_motion_fmu_codes(mode, code):
    assert parse_study({"motion": {"mode": mode}}).motion_parameters(0, 1)["mode"] == code


@pytest.mark.parametrize("section, key, value, code", [
    ("wear", "method", "paper", 0), ("wear", "method", "strip", 1),
    ("wear", "amplification", "none", 0), ("wear", "amplification", "linear", 1),
    ("wear", "amplification", "normal", 2), ("wear", "amplification", "gaussian", 3),
])
def test_wear_strings_map_to_the_wear_fmu_codes(section, key, value, code):
    assert parse_study({section: {key: value}}).wear_parameters(np.zeros(TREAD_POINTS), 1)[key] == code


def test_the_runner_hands_the_resolved_parameters_to_the_fmus(tmp_path):
    """What the FMUs of each chunk get: codes for the strings, [wheel] shared by crane, contact
    and wear, the cycles cut into chunks, one amplification seed per iteration in every chunk."""
    s = parse_study({
        "study": {"cycles_per_iteration": 5, "chunks": 2, "step": 0.0025},
        "crane": {"m_mast": 6500.0}, "motion": {"mode": "double", "placement": "random", "seed": 7},
        "wheel": {"R0": 0.3, "tread_width": 0.07, "rail_offset": 0.035, "friction": 0.25},
        "wear": {"method": "strip", "amplification": "gaussian", "seed": 10},
    })
    profile = np.linspace(0.0, 1e-5, TREAD_POINTS)
    states = {w: WheelState(profile.copy(), np.zeros(TREAD_POINTS)) for w in ("front", "rear")}
    specs = chunk_specs(s, "update", 2, states, tmp_path, compare=True)
    assert [sp.chunk for sp in specs] == [0, 1]
    for sp, (first, count) in zip(specs, [(10, 3), (13, 2)]):
        inst = sp.system["instances"]
        assert sp.system["step"] == 0.0025 and math.isclose(sp.stop / 0.0025, round(sp.stop / 0.0025))
        m = inst["motion"]["parameters"]
        assert (m["mode"], m["placement"], m["seed"], m["first_cycle"], m["n_cycles"]) == (2, 1, 7, first, count)
        c = inst["crane"]["parameters"]
        assert (c["R0"], c["mu"], c["m_mast"], c["EI_mast"]) == (0.3, 0.25, 6500.0, PAPER_CRANE["EI_mast"].value)
        for w in ("front", "rear"):
            k = inst[f"contact_{w}"]["parameters"]
            assert (k["R0"], k["tread_width"], k["rail_offset"], k["mu"]) == (0.3, 0.07, 0.035, 0.25)
            assert [k[f"wheel_dr[{j}]"] for j in range(TREAD_POINTS)] == list(profile)
            wear = inst[f"wear_{w}"]["parameters"]
            assert (wear["method"], wear["amplification"], wear["seed"]) == (1, 3, 12)
            assert (wear["R0"], wear["tread_width"]) == (0.3, 0.07)
            assert wear["output_path"].startswith(sp.grid_dir)
            assert inst[f"wear_{w}_paper"]["parameters"]["method"] == 0
        assert sp.wear_instances == ("wear_front", "wear_rear", "wear_front_paper", "wear_rear_paper")


@pytest.mark.parametrize("sigma, fixed, measured", [(2e-3, 2e-3, False), ("measured", 0.0, True)])
def test_sigma_is_a_number_or_measured_and_reaches_the_wear_fmus(sigma, fixed, measured, tmp_path):
    s = parse_study({"wear": {"sigma": sigma}})
    states = {w: WheelState(np.zeros(TREAD_POINTS), np.zeros(TREAD_POINTS)) for w in ("front", "rear")}
    inst = chunk_specs(s, "update", 0, states, tmp_path, compare=False)[0].system["instances"]
    for w in ("front", "rear"):
        p = inst[f"wear_{w}"]["parameters"]
        assert (p["sigma"], p["sigma_measured"]) == (fixed, measured)
    assert s.resolved()["wear"]["sigma"] == sigma


def test_out_overrides_the_output_of_the_file(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('[study]\noutput = "somewhere"\n')
    s = load_study(path, tmp_path / "here")
    assert s.output == tmp_path / "here"
    assert not (tmp_path / "here").exists()


def test_the_brute_force_study_is_the_paper_study_without_amplification_updated_every_100_cycles():
    """studies/brute_force.toml (issue 13): N = 1, no amplification, an update every 100 real
    cycles, at least 20,000 real cycles, every other physics setting as studies/paper.toml."""
    brute = load_study(ROOT / "studies" / "brute_force.toml")
    paper = load_study(ROOT / "studies" / "paper.toml")
    assert brute.wear.amplification == "none" and brute.wear.N_amp == 1
    assert brute.study.cycles_per_iteration == 100 and brute.study.profile_update is True
    assert brute.study.iterations * brute.study.cycles_per_iteration >= 20_000
    a, b = brute.resolved(), paper.resolved()
    for section in ("crane", "motion", "wheel", "contact"):
        assert a[section] == b[section], section
    differ = {k for k in a["wear"] if a["wear"][k] != b["wear"][k]}
    assert differ == {"amplification", "N_amp"}
    same_study = {"cycles_per_iteration", "chunks", "step", "scheme", "warmup", "wear_limit", "stage_bounds"}
    assert {k: a["study"][k] for k in same_study} == {k: b["study"][k] for k in same_study}


@pytest.mark.parametrize("name", ["life_half_tolerance.toml", "life_fixed_100.toml", "life_resimulate_20um.toml"])
def test_the_convergence_studies_are_the_paper_life_with_one_setting_changed(name):
    """studies/life_*.toml: studies/paper.toml's physics, its update variant, one integrator
    setting different (DESIGN 10.5)."""
    life = load_study(ROOT / "studies" / name)
    paper = load_study(ROOT / "studies" / "paper.toml")
    a, b = life.resolved(), paper.resolved()
    for section in ("crane", "motion", "wheel", "contact", "wear"):
        assert a[section] == b[section], section
    assert life.study.profile_update is True and not life.evolution.paper_beside
    unread = {"paper_beside", "cycle_jump", "sensitivity_sigma"}  # the paper scheme's and the other variants'
    if life.evolution.scheme == "fixed":
        unread |= {"tolerance", "max_step"}  # the adaptive controller's
    differ = {k for k in a["evolution"] if a["evolution"][k] != b["evolution"][k]} - unread
    assert differ in ({"tolerance"}, {"scheme"}, {"resimulate_depth"})


@pytest.mark.parametrize("name", ["quick.toml", "paper.toml", "paper_capped.toml", "paper_long.toml", "brute_force.toml"])
def test_the_shipped_studies_load(name):
    s = load_study(ROOT / "studies" / name)
    assert s.motion["mode"] == 2 and s.wear.method == "paper"


# ---- [evolution] (DESIGN 10) ------------------------------------------------------------------


def test_evolution_bad_settings_are_each_named_with_their_place(tmp_path):
    problems = _problems(tmp_path, '[evolution]\nscheme = "implicit"\ntolerance = 0.0\nmax_step = 0.5\nstride = 0\n')
    assert _has(problems, "[evolution] scheme", "paper", "fixed", "adaptive")
    assert _has(problems, "[evolution] tolerance", "greater than 0")
    assert _has(problems, "[evolution] max_step", "greater than or equal to 1")
    assert _has(problems, "[evolution] stride")
    problems = _problems(tmp_path, '[evolution]\ntolerance = -1e-6\nunknown = 1\n')
    assert _has(problems, "[evolution] tolerance") and _has(problems, "[evolution] unknown")
    problems = _problems(tmp_path, '[evolution]\nprobe = 3\nmean_cycles = 4\n')
    assert _has(problems, "[evolution] mean_cycles", "probe = 3")
    assert _has(_problems(tmp_path, '[evolution]\nmean_cycles = 0\n'), "[evolution] mean_cycles")
    assert _has(_problems(tmp_path, '[evolution]\nwarm_probe = 1\n'), "[evolution] warm_probe", "at least 2")
    assert _has(_problems(tmp_path, '[evolution]\nwarm_probe = -1\n'), "[evolution] warm_probe")
    problems = _problems(tmp_path, '[evolution]\nprobe = 4\nwarm_probe = 2\nmean_cycles = 3\n')
    assert _has(problems, "[evolution] mean_cycles", "warm_probe = 2")
    problems = _problems(tmp_path, '[evolution]\nresimulate_depth = -1e-6\nresimulate_tolerance = 2.0\n')
    assert _has(problems, "[evolution] resimulate_depth") and _has(problems, "[evolution] resimulate_tolerance")


def test_the_cycle_jump_with_random_placement_is_refused(tmp_path):
    problems = _problems(tmp_path, '[motion]\nplacement = "random"\n[evolution]\nscheme = "adaptive"\n')
    assert _has(problems, "[evolution] scheme", "random", "cycle jump")
    problems = _problems(tmp_path, '[motion]\nplacement = "random"\n[evolution]\ncycle_jump = true\n')
    assert _has(problems, "[evolution] cycle_jump", "random")


def test_the_paper_study_integrates_the_life_and_runs_the_paper_scheme_beside():
    study = load_study(ROOT / "studies" / "paper.toml")
    ev = study.evolution
    assert ev.scheme == "adaptive" and ev.cycles == 150_000 and ev.paper_beside and ev.cycle_jump
    assert ev.sigma == 0.0  # the life is the brute force's model: no extra spread
    assert study.wear.N_amp == 100 and study.study.max_update == 0.0  # the paper's own scheme beside it


# ---- [motion] placement = "log" (issue 17 item 4) ------------------------------------------------

FEM_LOG = "x0_m,z0_m,x1_m,z1_m\n16,18.666666666666668,53.333333333333336,5.6\n"  # DESIGN 4.2, L = 80 m, H = 28 m


def _log_study(tmp_path: Path, log: str, extra: str = "") -> Path:
    (tmp_path / "logs").mkdir(exist_ok=True)
    (tmp_path / "logs" / "moves.csv").write_text(log)
    path = tmp_path / "study.toml"
    path.write_text(f'[study]\noutput = "{tmp_path / "out"}"\n[motion]\nplacement = "log"\nlog = "logs/moves.csv"\n{extra}')
    return path


def test_a_log_of_the_fem_points_hands_the_fmus_the_fem_cycles(tmp_path):
    """The log is read from the study file's folder; its cycles reach the motion FMU as log_moves,
    and the references they make are the FEM placement's bit for bit (a fem study otherwise unchanged)."""
    from components.motion import schedule

    fem, log = parse_study({}), load_study(_log_study(tmp_path, FEM_LOG))
    assert "log_moves" not in fem.motion_parameters(0, 3) and "log" not in fem.resolved()["motion"]
    m = log.motion_parameters(0, 3)
    assert m["placement"] == 2 and m["log_moves"] == "16.0,18.666666666666668,53.333333333333336,5.6,2000.0"
    assert {k: v for k, v in m.items() if k not in ("placement", "log_moves")} == \
           {k: v for k, v in fem.motion_parameters(0, 3).items() if k != "placement"}
    a, b = schedule(**fem.motion_parameters(0, 3)), schedule(**m)
    t = np.arange(0.0, a.duration + 1.0, 0.005)
    out_a, out_b = a.evaluate(t, step=0.005), b.evaluate(t, step=0.005)
    assert all(np.array_equal(out_a[k], out_b[k]) for k in out_a)
    resolved = log.resolved()["motion"]
    assert (resolved["placement"], resolved["log"], resolved["log_cycles"]) == (2, "logs/moves.csv", 1)
    assert "log_moves" not in resolved and len(resolved["log_sha256"]) == 64


def test_the_cycles_follow_the_log_and_its_payload_reaches_the_crane(tmp_path):
    """Cycle c of the study drives log row c mod rows (the paper scheme's iteration 1 starts at
    cycle cycles_per_iteration); the row's payload is what the crane carries after the pick."""
    from orchestrator.engine.master import Master

    log = "x0_m , z0_m,x1_m,z1_m,payload_kg\n10,3.5,70,20,500\n\n42.25,27,0.5,1,3000\n5,5,5,5,0\n"
    study = load_study(_log_study(tmp_path, log))
    profile = np.zeros(TREAD_POINTS)
    states = {w: WheelState(profile.copy(), np.zeros(TREAD_POINTS)) for w in ("front", "rear")}
    spec = chunk_specs(study, "update", 1, states, tmp_path, compare=False)[0]  # cycles 100 .. 199
    m = spec.system["instances"]["motion"]["parameters"]
    assert m["first_cycle"] == 100 and MotionParameters(**m).log_rows[100 % 3] == (42.25, 27.0, 0.5, 1.0, 3000.0)
    from components.motion import rack_positions

    assert [rack_positions(MotionParameters(**m), c) for c in (100, 101, 102)] == \
           [[(42.25, 27.0), (0.5, 1.0)], [(5.0, 5.0), (5.0, 5.0)], [(10.0, 3.5), (70.0, 20.0)]]
    master = Master({**spec.system, "stop": 9.0})
    try:
        master.initialize()
        master.run(stop=9.0)  # past the pick at I/O (8 s): the first load rides on the carriage
        assert float(master.get("crane.m_payload")) == 3000.0
    finally:
        master.free()


def test_the_cycle_jump_needs_a_log_of_one_move(tmp_path):
    two = "x0_m,z0_m,x1_m,z1_m\n16,18,53,5.6\n20,10,60,2\n"
    for extra, place in (('[evolution]\nscheme = "adaptive"\n', "[evolution] scheme"),
                         ("[evolution]\ncycle_jump = true\n", "[evolution] cycle_jump")):
        with pytest.raises(ConfigError) as info:
            load_study(_log_study(tmp_path, two, extra))
        assert _has(info.value.problems, place, "logs/moves.csv", "2 different cycles", "all rows equal")
        assert not (tmp_path / "out").exists()
    same = "x0_m,z0_m,x1_m,z1_m\n16,18,53,5.6\n16,18,53,5.6\n16.0,18,53,5.60\n"
    study = load_study(_log_study(tmp_path, same, '[evolution]\nscheme = "adaptive"\n'))
    assert study.evolution.scheme == "adaptive" and study.resolved()["motion"]["log_cycles"] == 3


def test_a_bad_log_is_refused_with_every_place(tmp_path):
    log = "x0_m,z0_m,x1_m,z1_m,payload_kg\n16,abc,53,5.6,100\n90,10,5,30,-1\n1,2,3\n16,18,53,5.6,\n"
    with pytest.raises(ConfigError) as info:
        load_study(_log_study(tmp_path, log))
    f = tmp_path / "logs" / "moves.csv"
    assert info.value.problems == [
        f"{f}: line 2: z0_m: 'abc' is not a finite number",
        f"{f}: line 3: x0_m: 90 m lies outside the rack (0 to [motion] rack_length = 80 m)",
        f"{f}: line 3: z1_m: 30 m lies outside the rack (0 to [motion] rack_height = 28 m)",
        f"{f}: line 3: payload_kg: -1 kg is negative",
        f"{f}: line 4: 3 values, the header names 5",
        f"{f}: line 5: payload_kg: '' is not a finite number"]
    for text, words in (("", ("the duty log is empty", "x0_m,z0_m,x1_m,z1_m[,payload_kg]")),
                        ("x0_m,z0_m,x1_m,z1_m\n", ("holds no cycle",)),
                        ("x_m,z_m\n1,2\n", ("line 1", "unknown column(s) 'x_m', 'z_m'", "missing x0_m"))):
        with pytest.raises(ConfigError) as info:
            load_study(_log_study(tmp_path, text))
        assert _has(info.value.problems, str(f), *words), info.value.problems
    # the rack the log is checked against is the study's, in the study's mode
    with pytest.raises(ConfigError) as info:
        load_study(_log_study(tmp_path, "x0_m,z0_m\n70,5\n", 'mode = "single"\nrack_length = 60.0\n'))
    assert info.value.problems == [f"{f}: line 2: x0_m: 70 m lies outside the rack (0 to [motion] rack_length = 60 m)"]
    assert _has(_problems(tmp_path, '[motion]\nplacement = "log"\n'), "[motion] log", "needs the duty log")
    assert _has(_problems(tmp_path, '[motion]\nplacement = "log"\nlog = "nothere.csv"\n'), "[motion] log",
                f"no duty log at {tmp_path / 'nothere.csv'}")
    assert _has(_problems(tmp_path, '[motion]\nlog = "moves.csv"\n'), "[motion] log", 'only with placement = "log"')
    assert _has(_problems(tmp_path, '[motion]\nlog_moves = "1,2,3,4,5"\n'), "[motion] log_moves", "set by the study runner")
