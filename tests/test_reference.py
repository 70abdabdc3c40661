"""References: analytic derivatives equal finite differences; the paper's two at t = 0."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lbcl_mj.control.reference import sum_of_sines

CIRCULAR = sum_of_sines([0.7, 0.7], math.pi / 4, [math.pi / 2, 0.0], 0.0)
SINUSOID = sum_of_sines([0.7, math.pi / 4], math.pi / 4, 0.0, 0.0)
MULTI = sum_of_sines(
    [[0.5, 0.2], [0.3, 0.1]], [[0.7, 2.1], [1.3, 3.3]], [[0, 1], [2, 3]], [0.1, -0.2]
)


@pytest.mark.parametrize("ref", [CIRCULAR, SINUSOID, MULTI])
def test_derivatives_match_central_differences(ref):
    h = 1e-5
    for t in (0.0, 1.3, 7.9):
        _x, xd, xdd = ref(t)
        np.testing.assert_allclose(xd, (ref(t + h)[0] - ref(t - h)[0]) / (2 * h), atol=1e-8)
        np.testing.assert_allclose(xdd, (ref(t + h)[1] - ref(t - h)[1]) / (2 * h), atol=1e-8)


def test_paper_references():
    t = 1.7
    np.testing.assert_allclose(
        CIRCULAR(t)[0], 0.7 * np.array([math.cos(math.pi * t / 4), math.sin(math.pi * t / 4)])
    )
    np.testing.assert_allclose(
        SINUSOID(t)[0], np.array([0.7, math.pi / 4]) * math.sin(math.pi * t / 4)
    )
