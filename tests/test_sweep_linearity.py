"""The quick study's IBC response is odd in the input to within an even-order term: no scatter.

A plant whose response is analytic in the input theta has z(theta) = z0 + T theta +
Q(theta, theta) + O(theta^3) (Taylor).  For a pair of sweep cases at +A and -A (phases Phi and
Phi + 180 deg) the odd part o(A) = (z(+A) - z(-A)) / 2 = T theta + O(A^3) is linear in A
(superposition: o(2A) = 2 o(A) to O(A^3)) and the even part e(A) = (z(+A) + z(-A)) / 2 - z0 =
Q(theta, theta) + O(A^4) grows as A^2 (e(2A) = 4 e(A) to O(A^4)).  A scatter of the trimmed z
that does not depend on the input (RMS sigma, independent from case to case) adds about
sigma / sqrt(2) to both parts at every amplitude: it would hold e(A) near sigma / sqrt(2) (so
e(2A) ~ e(A)) and spoil o(2A) = 2 o(A) at the small amplitude.

The 144-case quick sweep's identification residual at 0.5 deg (3P: 27 %, an RMS residual of
0.022 nondimensional, docs/study.md) read as such a scatter would give sigma ~ 0.02, i.e.
e(0.5 deg) ~ 0.015 and o(1 deg) / o(0.5 deg) off 2 by ~ 0.3.  Measured with the free-wake CA
at 3P, Phi = 150 / 330 deg: e(0.5) = 0.011, e(1) = 0.030, o(0.5) = 0.096, o(1) = 0.197, so
o(1) / o(0.5) = 2.04 and e(1) / e(0.5) = 2.7.  The trim/wake loop tolerances (control
0.05 deg, geometry and relaxation 5e-3 R) move z of a 0.5 deg 3P case by 0.002 on average
(0.006 at most) against the same trims with tolerances ten times tighter, and a start from
another case's result by 0.001-0.005 (docs/study.md, "Where the identification residual
comes from"), so e and o carry errors of that size; the thresholds leave it as margin:
1.85 < o(1) / o(0.5) < 2.2, e(1) / e(0.5) > 2 (an input-independent scatter gives ~ 1),
e(0.5) / o(0.5) < 0.2.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from conftest import run_trim

pytestmark = [
    pytest.mark.integration,
    pytest.mark.slow,  # baseline + 4 free-wake IBC trims: make test-slow
    pytest.mark.skipif(not os.environ.get("ROTORCORE_SLOW"), reason="slow: make test-slow"),
]


def test_quick_3p_response_is_odd_plus_an_even_order_term(quick_trim):
    path, base = quick_trim
    z0 = np.asarray(base["z"], dtype=float)

    def z(amp, phase):
        return np.asarray(run_trim("--ibc", f"3:{amp}@{phase}", "--from", path)["z"], float)

    parts = {}
    for a in (0.5, 1.0):
        zp, zm = z(a, 150), z(a, 330)
        parts[a] = (np.linalg.norm((zp - zm) / 2), np.linalg.norm((zp + zm) / 2 - z0))
    (o1, e1), (o2, e2) = parts[0.5], parts[1.0]
    assert 1.85 < o2 / o1 < 2.2  # superposition of the odd part
    assert e2 / e1 > 2.0  # the even part grows with A (A^2), not an input-independent scatter
    assert e1 / o1 < 0.2
