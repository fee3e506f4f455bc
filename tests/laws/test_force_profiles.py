import numpy as np
import pytest

from safeadmit_drake.laws.force_profiles import paper_force, table_force

A = np.array([1.0, 0.0])


@pytest.mark.parametrize("t", [10.0, 11.0, 20.0, 21.0])
def test_smooth_profile_is_continuous_at_the_breaks(t):
    before, after = paper_force(t - 1e-9, A)[0], paper_force(t, A)[0]
    assert after == pytest.approx(before, abs=1e-7)


def test_smooth_profile_values():
    assert paper_force(5.0, A)[0] == 0.0
    assert paper_force(10.5, A)[0] == pytest.approx(1.0)
    assert paper_force(15.0, A)[0] == 2.0
    assert paper_force(20.5, A)[0] == pytest.approx(1.0)
    assert paper_force(25.0, A)[0] == 0.0
    np.testing.assert_array_equal(paper_force(15.0, [1.0, -0.5]), [2.0, -1.0])


def test_literal_profile_jumps_where_the_printed_formula_does():
    # 1 - cos(0.3π·10) = 2 at t = 10 (jump from 0); 1 - cos(3.3π) ≈ 1.588 before t = 11.
    assert paper_force(10.0 - 1e-9, A, "paper-literal")[0] == 0.0
    assert paper_force(10.0, A, "paper-literal")[0] == pytest.approx(2.0)
    assert paper_force(11.0 - 1e-9, A, "paper-literal")[0] == pytest.approx(1.5878, abs=1e-4)
    assert paper_force(21.0 - 1e-9, A, "paper-literal")[0] == pytest.approx(1.5878, abs=1e-4)
    assert paper_force(21.0, A, "paper-literal")[0] == 0.0


def test_table_profile_interpolates_and_holds():
    times, values = [0.0, 1.0, 2.0], [[0.0, 0.0], [2.0, 1.0], [0.0, 0.0]]
    np.testing.assert_allclose(table_force(0.5, times, values), [1.0, 0.5])
    np.testing.assert_allclose(table_force(5.0, times, values), [0.0, 0.0])
