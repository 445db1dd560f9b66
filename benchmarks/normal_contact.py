"""Cost of one Kik-Piotrowski normal-contact solve in C (components/native/normal_contact.c), the
unit of the patch table the contact FMU would build at setup (401 offsets x about 6 forces).

Compiles normal_contact.c with contact_geometry.c into a temporary shared library, samples the
gap with cg_gap_sample at 0.1 mm (and 0.2 mm) and times nc_solve at 68 kN on the new wheel, a
worn tread with a shoulder and a two-point groove.  Prints ``normal contact <case>: X us`` and
the time of a 401 x 6 table (process CPU time: the machine may be shared).
"""

from __future__ import annotations

import ctypes
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from components.contact import normal  # noqa: E402
from components.contact.geometry import WheelProfile  # noqa: E402

Y_T = np.linspace(0.0, 0.060, 61)
WORN = np.zeros(61)
WORN[15:46] = 1e-3 * np.array([0.0, 0.0, 0.01, 0.02, 0.03, 0.09, 0.19, 0.3, 0.39, 0.42, 0.44, 0.44, 0.42, 0.37, 0.32,
                               0.29, 0.29, 0.29, 0.29, 0.29, 0.28, 0.25, 0.22, 0.19, 0.17, 0.15, 0.12, 0.08, 0.04,
                               0.01, 0.0])
GROOVE = np.maximum(0.0, 3e-4 - (0.2 - np.sqrt(np.maximum(0.2**2 - (Y_T - 0.030) ** 2, 0.0))))
CASES = {"new wheel": np.zeros(61), "worn shoulder": WORN, "two-point groove": GROOVE}


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        lib_path = Path(tmp) / "libnc.so"
        native = ROOT / "components" / "native"
        subprocess.run(["gcc", "-std=gnu99", "-O2", "-fPIC", "-shared", "-o", str(lib_path), str(native / "normal_contact.c"),
                        str(native / "contact_geometry.c"), "-lm"], check=True)
        lib = ctypes.CDLL(str(lib_path))
        d, pd = ctypes.c_double, ctypes.POINTER(ctypes.c_double)
        lib.nc_solve.argtypes = [d, d, pd, pd, pd, ctypes.c_int, d, d, d, ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p,
                                 ctypes.c_char_p, ctypes.c_int]
        work, out, err = ctypes.create_string_buffer(200_000), ctypes.create_string_buffer(8192), ctypes.create_string_buffer(256)
        for spacing in (1e-4, 2e-4):
            for name, dr in CASES.items():
                g = normal.sample_gap(WheelProfile(dr), 0.030, 0.0, spacing)
                arrays = [np.ascontiguousarray(a, dtype=float) for a in (g.gap, g.r_roll, g.gamma)]
                pointers = [a.ctypes.data_as(pd) for a in arrays]
                repeats = 200
                start = time.process_time()
                for _ in range(repeats):
                    rc = lib.nc_solve(g.y0, g.spacing, *pointers, arrays[0].size, 68e3, 2.1e11, 0.3, 16, work, out, err, 256)
                seconds = (time.process_time() - start) / repeats
                assert rc == 0, err.value
                print(f"normal contact {name} ({spacing * 1e3:.1f} mm gap): {seconds * 1e6:.0f} us "
                      f"(401 x 6 table: {seconds * 401 * 6:.2f} s)")


if __name__ == "__main__":
    main()
