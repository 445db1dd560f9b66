"""The crane system feeds every input of every wear instance exactly once: rolled distance and
speed from the crane, every patch slot and every strip slot and gross_slip from its wheel's contact
(same names on both sides, components.variables MAX_PATCHES and MAX_STRIPS)."""

from collections import Counter

from components.variables import MAX_PATCHES, MAX_STRIPS
from components.wear import VARIABLES as WEAR
from orchestrator.crane_system import crane_system


def test_every_wear_input_is_connected_once_to_its_wheels_contact_or_the_crane():
    system = crane_system({}, {}, {"front": {}, "rear": {}}, {"front": {}, "rear": {}}, stop=1.0,
                          extra_wear={"wear_front_paper": {}})
    inputs = {v.name for v in WEAR if v.causality == "input"}
    assert sum(v.name.startswith("patch_") for v in WEAR if v.causality == "input") == 6 * MAX_PATCHES
    assert sum(v.name.startswith("strip_") for v in WEAR if v.causality == "input") == 5 * MAX_STRIPS
    for wear, wheel in (("wear_front", "front"), ("wear_rear", "rear"), ("wear_front_paper", "front")):
        feeding = {c["dst"].split(".", 1)[1]: c["src"] for c in system["connections"] if c["dst"].startswith(f"{wear}.")}
        counts = Counter(c["dst"] for c in system["connections"] if c["dst"].startswith(f"{wear}."))
        assert set(feeding) == inputs and max(counts.values()) == 1, wear
        for name, src in feeding.items():
            if name in ("s_roll", "V"):
                assert src == f"crane.{name}_{wheel}"
            else:
                assert src == f"contact_{wheel}.{name}"
