"""The Gaussian basis and its centres (EQUATIONS item 6)."""

import math

import numpy as np
import pytest

from ailc.controllers.rbf import diagonal_centres, gaussian_basis


def test_basis_by_hand_two_inputs():
    centres = [[-1.0, -0.5], [0.0, 0.0], [1.0, 2.0]]
    z, b = [0.2, -0.3], [0.5, 2.0]
    expect = [math.exp(-((0.2 - c0) ** 2 / (2 * 0.25) + (-0.3 - c1) ** 2 / (2 * 4.0))) for c0, c1 in centres]
    assert gaussian_basis(z, centres, b) == pytest.approx(expect, rel=1e-14)


def test_basis_peaks_at_its_centre_and_uses_each_width():
    xi = gaussian_basis([0.3], [[0.3], [0.8]], 0.5)
    assert xi[0] == 1.0
    assert xi[1] == pytest.approx(math.exp(-0.5), rel=1e-14)  # one width away


def test_paper_centres_are_evenly_spaced_and_shared_by_every_input():
    c = diagonal_centres(9, [(-1, 1), (-1, 1)])
    assert c.shape == (9, 2)
    np.testing.assert_allclose(c[:, 0], np.linspace(-1, 1, 9))
    np.testing.assert_array_equal(c[:, 0], c[:, 1])
    c = diagonal_centres(3, [(0, 1), (10, 30)])
    np.testing.assert_allclose(c, [[0, 10], [0.5, 20], [1, 30]])
