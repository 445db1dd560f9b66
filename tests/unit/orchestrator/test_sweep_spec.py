"""The [sweep] section: cases of each mode, and every bad specification reported at once before anything runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orchestrator.engine.errors import ConfigError
from orchestrator.sweep import Axis, SweepSpec, case_parameters, load_sweep, parse_sweep, parse_sweep_study
from orchestrator.sweep_report import cycles_until_limit, planning, spread

BASE = {"study": {"name": "s", "iterations": 2, "cycles_per_iteration": 2}, "motion": {"mode": "double"}}


def doc(sweep: dict, **sections) -> dict:
    out = {k: dict(v) for k, v in BASE.items()}
    out.update(sections)
    out["sweep"] = sweep
    return out


def problems(raw, out=None) -> list[str]:
    with pytest.raises(ConfigError) as e:
        parse_sweep_study(raw, "s.toml", out)
    return e.value.problems


def test_grid_is_the_product_with_the_last_axis_fastest():
    spec = parse_sweep({"axes": {"motion.m_load": [1000.0, 2000.0], "wheel.friction": [0.2, 0.3, 0.4]}})
    cases = case_parameters(spec)
    assert len(cases) == 6
    assert cases[0] == {"motion.m_load": 1000.0, "wheel.friction": 0.2}
    assert cases[1] == {"motion.m_load": 1000.0, "wheel.friction": 0.3}
    assert cases[5] == {"motion.m_load": 2000.0, "wheel.friction": 0.4}


def test_zip_pairs_the_axes():
    spec = parse_sweep({"mode": "zip", "axes": {"motion.m_load": [1000, 2000], "motion.a_travel": [0.3, 0.6]}})
    assert case_parameters(spec) == [{"motion.m_load": 1000, "motion.a_travel": 0.3},
                                     {"motion.m_load": 2000, "motion.a_travel": 0.6}]


def test_mixed_integers_and_floats_become_floats_of_one_column_type():
    spec = parse_sweep({"axes": {"motion.m_load": [1000, 2500.5]}})
    assert [type(c["motion.m_load"]) for c in case_parameters(spec)] == [float, float]


def test_random_is_seeded_and_within_the_range():
    raw = {"mode": "random", "samples": 50, "seed": 3,
           "axes": {"wheel.friction": {"low": 0.1, "high": 0.3}, "motion.seed": {"low": 0, "high": 9, "integer": True}}}
    a, b = case_parameters(parse_sweep(raw)), case_parameters(parse_sweep(raw))
    assert a == b
    assert a != case_parameters(parse_sweep({**raw, "seed": 4}))
    f = np.array([c["wheel.friction"] for c in a])
    s = [c["motion.seed"] for c in a]
    assert f.min() >= 0.1 and f.max() < 0.3
    assert all(isinstance(v, int) and 0 <= v <= 9 for v in s)
    assert len(set(s)) > 5  # the whole integer range is drawn, both ends included


def test_latin_hypercube_puts_one_sample_in_each_stratum():
    n = 10
    spec = parse_sweep({"mode": "lhs", "samples": n, "seed": 1,
                        "axes": {"wheel.friction": {"low": 0.1, "high": 0.2}, "motion.a_travel": {"low": 0.3, "high": 0.8}}})
    cases = case_parameters(spec)
    for name, lo, hi in (("wheel.friction", 0.1, 0.2), ("motion.a_travel", 0.3, 0.8)):
        strata = sorted(int((c[name] - lo) / (hi - lo) * n) for c in cases)
        assert strata == list(range(n))


def test_axis_pick_covers_choices_and_integer_ends():
    choices = Axis("motion.mode", values=("single", "double", "quadruple"))
    assert [choices.pick(u) for u in (0.0, 0.34, 0.99)] == ["single", "double", "quadruple"]
    ints = Axis("motion.seed", low=2, high=4, integer=True)
    assert [ints.pick(u) for u in (0.0, 0.5, 0.999)] == [2, 3, 4]


def test_bad_specification_lists_every_problem_at_once():
    bad = {"mode": "zip", "samples": 3, "colour": "red",
           "axes": {"motion.m_load": [1000, 2000, 3000], "wheel.friction": [0.2, 0.3], "m_load": [1],
                    "rack.height": [1], "study.output": ["x"], "motion.a_travel": []}}
    p = problems(doc(bad))
    text = "\n".join(p)
    assert "[sweep] colour: unknown key" in text
    assert "[sweep] samples: only for random and lhs" in text
    assert "[sweep.axes] m_load: address a field as \"section.field\"" in text
    assert "[sweep.axes] rack.height: unknown section 'rack'" in text
    assert "[sweep.axes] study.output: cannot be swept" in text
    assert "[sweep.axes] motion.a_travel: needs at least one value" in text
    assert len(p) == 6


def test_zip_axes_of_unequal_length():
    p = problems(doc({"mode": "zip", "axes": {"motion.m_load": [1000, 2000, 3000], "wheel.friction": [0.2, 0.3]}}))
    assert p == ["[sweep] axes: a zip sweep needs axes of equal length, got motion.m_load 3, wheel.friction 2"]


@pytest.mark.parametrize("sweep, expected", [
    ({"mode": "random", "axes": {"wheel.friction": {"low": 0.1, "high": 0.3}}}, "[sweep] samples: a random sweep needs the number of samples"),
    ({"mode": "lhs", "samples": 0, "axes": {"wheel.friction": {"low": 0.1, "high": 0.3}}}, "[sweep] samples: must be a positive integer, got 0"),
    ({"mode": "random", "samples": 2, "axes": {"wheel.friction": {"low": 0.3, "high": 0.3}}}, "[sweep.axes] wheel.friction: low (0.3) must be below high (0.3)"),
    ({"mode": "random", "samples": 2, "axes": {"wheel.friction": {"low": 0.1}}}, "[sweep.axes] wheel.friction: a range needs high"),
    ({"mode": "random", "samples": 2, "axes": {"motion.seed": {"low": 0, "high": 2.5, "integer": True}}},
     "[sweep.axes] motion.seed: high must be a whole number for an integer range, got 2.5"),
    ({"mode": "grid", "axes": {"wheel.friction": {"low": 0.1, "high": 0.3}}}, "[sweep.axes] wheel.friction: a grid sweep needs a list of values"),
    ({"mode": "sobol", "axes": {"wheel.friction": [0.1]}}, "[sweep] mode: 'sobol' is not one of grid, zip, random, lhs"),
    ({"axes": {}}, "[sweep] axes: needs at least one axis"),
    ({"axes": {"wheel.friction": [0.1, math.inf]}}, "[sweep.axes] wheel.friction[1]: must be finite, got inf"),
    ({"axes": {"wheel.friction": [0.1, "x"]}}, "[sweep.axes] wheel.friction: values must be of one kind"),
    ({"workers": -1, "axes": {"wheel.friction": [0.1]}}, "[sweep] workers: must be an integer from 0 to 256, got -1"),
    ({"axes": {"motion.m_load": list(range(1, 400)), "motion.seed": list(range(400))}},
     "[sweep] axes: the grid has 159,600 cases, more than 100,000"),
])
def test_each_bad_field_is_named_with_its_reason(sweep, expected):
    assert any(p.startswith(expected) for p in problems(doc(sweep))), problems(doc(sweep))


def test_missing_sweep_section():
    assert problems(BASE)[0].startswith("[sweep]: missing")


def test_bad_values_in_cases_are_reported_with_their_cases_before_anything_runs(tmp_path):
    raw = doc({"axes": {"wheel.friction": [0.2, 1.5, 2.0], "motion.m_load": [1000.0, -5.0], "motion.colour": [1]}})
    p = problems(raw, tmp_path / "out")
    text = "\n".join(p)
    assert "[wheel] friction: Input should be less than or equal to 1 (got 1.5) (cases 2, 3)" in text
    assert "[wheel] friction: Input should be less than or equal to 1 (got 2.0) (cases 4, 5)" in text
    assert "m_load" in text and "(cases 1, 3, 5)" in text
    assert "[motion] colour: unknown motion parameter" in text and "(every case)" in text
    assert not (tmp_path / "out").exists()


def test_base_study_and_spec_problems_together():
    raw = doc({"mode": "nope", "axes": {"wheel.friction": [0.2]}}, wear={"method": "magic"})
    text = "\n".join(problems(raw))
    assert "[sweep] mode" in text and "[wear] method" in text


def test_cases_carry_their_parameters_serially_and_a_stable_hash(tmp_path):
    sweep = parse_sweep_study(doc({"axes": {"motion.m_load": [1000.0, 2000.0]}}), "s.toml", tmp_path)
    a, b = sweep.cases
    assert a.raw["motion"]["m_load"] == 1000.0 and b.raw["motion"]["m_load"] == 2000.0
    assert a.raw["study"]["workers"] == 0 and sweep.studies[1].motion["m_load"] == 2000.0
    assert a.case_hash != b.case_hash
    again = parse_sweep_study(doc({"axes": {"motion.m_load": [1000.0, 3000.0]}}), "s.toml", tmp_path / "elsewhere")
    assert again.cases[0].case_hash == a.case_hash  # same case, other output: the same case
    assert again.cases[1].case_hash != b.case_hash


def test_shipped_sweep_studies_are_valid():
    from pathlib import Path

    root = Path(__file__).resolve().parents[3] / "studies"
    payload = load_sweep(root / "sweep_payload_speed.toml")
    assert len(payload.cases) == 12 and {a.name for a in payload.spec.axes} == {"motion.m_load", "motion.a_travel", "wheel.friction"}
    mc = load_sweep(root / "maintenance_montecarlo.toml")
    assert len(mc.cases) == 16 and all(s.motion["placement"] == 1 for s in mc.studies)
    assert len({(c.parameters["motion.seed"], c.parameters["crane.irr_seed"]) for c in mc.cases}) == 16


def test_cycles_to_limit_interpolates_within_the_run_and_extrapolates_the_last_rate():
    cycles = [1000.0, 2000.0, 3000.0]
    depth = [0.2e-3, 0.5e-3, 1.1e-3]
    r = cycles_until_limit(cycles, depth, 1.0e-3)
    assert not r.extrapolated and r.cycles == pytest.approx(2000.0 + 0.5 / 0.6 * 1000.0)
    r = cycles_until_limit(cycles[:2], depth[:2], 1.0e-3)
    assert r.extrapolated and r.cycles == pytest.approx(2000.0 + 0.5e-3 / (0.3e-3 / 1000.0))
    r = cycles_until_limit([1000.0, 2000.0], [0.2e-3, 0.2e-3], 1.0e-3)
    assert r.cycles is None and not r.extrapolated
    # a linear curve from the new wheel: the limit at limit / rate, whichever way it is found
    assert cycles_until_limit([500.0], [0.1e-3], 1.0e-3).cycles == pytest.approx(5000.0)
    with pytest.raises(ValueError, match="limit"):
        cycles_until_limit(cycles, depth, 0.0)


def test_spread_gives_the_median_and_the_band_over_cases():
    import pandas as pd

    rows = []
    for case in range(21):
        rate = 1e-7 * (1 + case)  # depth per cycle
        for it in (1, 2):
            for wheel in ("front", "rear"):
                rows.append({"case": case, "variant": "update", "iteration": it, "wheel": wheel, "real_cycles": it * 1000,
                             "depth_max": it * 1000 * rate * (1 if wheel == "front" else 1e-3), "depth_max_mm": 0.0})
    plan = planning(pd.DataFrame(rows), {c: 1e-3 for c in range(21)})
    expected = np.array([1e-3 / (1e-7 * (1 + c)) for c in range(21)])
    front = spread(plan).set_index("wheel").loc["front"]
    assert front["median"] == pytest.approx(np.median(expected))
    assert front["p5"] == pytest.approx(np.percentile(expected, 5)) and front["p95"] == pytest.approx(np.percentile(expected, 95))
    assert front["extrapolated"] == 4  # 2000 cycles at 2e-7 (1 + case) m per cycle reach 1 mm from case 4 on
    assert spread(plan).set_index("wheel").loc["rear", "extrapolated"] == 21
