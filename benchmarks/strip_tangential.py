"""Cost of the strip-exact tangential solution (components/native/strip_tangential.c) per patch.

The Hertz patch of issue 9 (a = 8, b = 4 mm, 82 kN, G = 82 GPa, nu = 0.28, mu = 0.3) cut into
12 Chebyshev strips; the C function is timed in a C loop (process CPU time around 20000 calls,
best of 5, so neither ctypes, Python nor other processes on a shared machine are in the
figure).  Prints one line per case, ``strip tangential: X us per patch (12 strips), <case>``:
pure longitudinal creepage (closed form), a typical crane spin and the spin case of issue 9
(direction equation integrated).
"""

from __future__ import annotations

import ctypes
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from components.contact.fastsim import flexibilities  # noqa: E402
from components.contact.kalker import kalker_coefficients  # noqa: E402

A, B, N, G, NU, MU = 0.008, 0.004, 82.0e3, 82.0e9, 0.28, 0.3
STRIPS = 12
CALLS = 20000

HARNESS = r"""
#include <time.h>
#include "strip_tangential.h"
double time_strip_tangential(int calls, int n, const double *y, const double *w, const double *xl,
                             const double *p, const double *q, double L1, double L2, double L3,
                             double mu, double xi, double eta, double phi, int bound) {
    struct timespec t0, t1;
    st_result r;
    double sink = 0.0;
    int i;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t0);
    for (i = 0; i < calls; i++) {
        strip_tangential(n, y, w, xl, p, q, L1, L2, L3, mu, xi * (1.0 + 1e-12 * (i & 3)), eta, phi, 3.0, bound, 0, &r);
        sink += r.Fx;
    }
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t1);
    return sink == 12345.0 ? 0.0 : ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / calls;
}
"""


def hertz_strips(n: int):
    """Chebyshev strips across the Hertz ellipse (as tests/unit/contact/test_strip_tangential.py)."""
    theta = np.pi * np.arange(n + 1) / n
    y = -B * np.cos(0.5 * (theta[:-1] + theta[1:]))
    w = np.diff(-B * np.cos(theta))
    lateral = 1.0 - (y / B) ** 2
    xl = A * np.sqrt(lateral)
    p = 3.0 * N / (2.0 * np.pi * A * B) * np.sqrt(lateral)
    q = 2.0 * N / (np.pi * A * B) * lateral
    return y, w, xl, p * N / np.sum(0.5 * np.pi * p * xl * w), q * N / np.sum(4.0 / 3.0 * q * xl * w)


def main() -> None:
    native = ROOT / "components" / "native"
    with tempfile.TemporaryDirectory() as tmp:
        harness = Path(tmp) / "harness.c"
        harness.write_text(HARNESS)
        lib_path = Path(tmp) / "libstbench.so"
        subprocess.run(["gcc", "-std=gnu99", "-O2", "-fPIC", "-shared", "-I", str(native), "-o", str(lib_path),
                        str(harness), str(native / "strip_tangential.c"), "-lm"], check=True)
        lib = ctypes.CDLL(str(lib_path))
    D, PD = ctypes.c_double, ctypes.POINTER(ctypes.c_double)
    lib.time_strip_tangential.argtypes = [ctypes.c_int, ctypes.c_int] + [PD] * 5 + [D] * 7 + [ctypes.c_int]
    lib.time_strip_tangential.restype = D
    strips = [(D * STRIPS)(*v) for v in hertz_strips(STRIPS)]
    L1, L2, L3 = flexibilities(A, B, G, *kalker_coefficients(A / B, NU))
    cases = [("pure xi = 1e-3, elliptic bound", 1e-3, 0.0, 0.0, 0),
             ("pure xi = 1e-3, parabolic bound", 1e-3, 0.0, 0.0, 1),
             ("crane spin xi = 3e-4, phi = 0.1 1/m, elliptic", 3e-4, 0.0, 0.1, 0),
             ("spin case eta = -6.25e-4, phi = 0.625 1/m, elliptic", 0.0, -6.25e-4, 0.625, 0),
             ("spin case eta = -6.25e-4, phi = 0.625 1/m, parabolic", 0.0, -6.25e-4, 0.625, 1)]
    for name, xi, eta, phi, bound in cases:
        ns = min(lib.time_strip_tangential(CALLS, STRIPS, *strips, L1, L2, L3, MU, xi, eta, phi, bound)
                 for _ in range(5))
        print(f"strip tangential: {ns * 1e-3:.2f} us per patch ({STRIPS} strips), {name}")


if __name__ == "__main__":
    main()
