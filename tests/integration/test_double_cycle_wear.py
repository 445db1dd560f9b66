"""The double cycle's wear does not move with the contact's numerics (issue 19).

The six instances of DESIGN 2.1 over one FEM 9.851 double cycle at H = 5 ms, as
benchmarks/components.py runs it, with both wear methods: the worn volumes of both wheels
within 1e-6 of those of commit 97364d4 (the Jacobian by forward differences), measured on
that commit and kept here.  The Jacobian enters the wear only through the crane's local creep
law between communication points (DESIGN 5.5), so a more exact one may move the volumes by
the law's own fit error times the change (measured 3.0e-7 at most: the rear wheel, method
strip), never by more: a larger change means the physics changed.

Method "paper" was measured again when its physics did change on purpose: the patch's mean
sliding speed became P_fric over the traction's magnitude integrated over the patch instead of
over the resultant |F_t| (DESIGN 6.5; bounded where traction of two directions cancels).  On
the new wheel that moved its volumes by -4.4e-6 (front) and -2.4e-4 (rear), measured on the
commit that made it; method "strip" does not read v_slide and kept the values of 97364d4.
"""

from __future__ import annotations

import math

import pytest

from components.crane import crane_parameters
from components.motion import schedule
from orchestrator.crane_system import crane_system
from orchestrator.engine.master import simulate

H = 0.005
#: (wear method, signal) -> m^3 after the double cycle, measured on commit 97364d4
VOLUMES_97364D4 = {
    (1, "wear_front.volume"): 5.10255278113751e-10,
    (1, "wear_rear.volume"): 9.295419780086536e-13,
    (0, "wear_front.volume"): 7.616584816405515e-10,  # v_slide over integral |p| dA (see above)
    (0, "wear_rear.volume"): 2.5146934799621497e-11,
    (0, "wear_front.volume_archard"): 9.521951213887375e-10,
    (0, "wear_rear.volume_archard"): 3.141693711445815e-11,
}


@pytest.mark.parametrize("method", [1, 0])
def test_double_cycle_wear_volumes_are_those_of_the_forward_difference_jacobian(fmu_path, method):
    for name in ("motion", "crane", "contact", "wear"):
        fmu_path(name)
    signals = [name for m, name in VOLUMES_97364D4 if m == method]
    stop = math.ceil(schedule(n_cycles=1).duration / H) * H
    system = crane_system({"n_cycles": 1}, crane_parameters(), {"front": {}, "rear": {}},
                          {"front": {"method": method}, "rear": {"method": method}}, stop=stop, step=H, record=signals)
    frame = simulate(system).frame()
    for name in signals:
        assert frame[name].iloc[-1] == pytest.approx(VOLUMES_97364D4[method, name], rel=1e-6, abs=0), name
