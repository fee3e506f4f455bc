import numpy as np
import pytest

from safeadmit_drake.laws.admittance import second_order_matrix
from safeadmit_drake.laws.lyapunov import (
    PAPER_LYAPUNOV,
    NoCommonLyapunovError,
    common_lyapunov_function,
    is_common_lyapunov,
    lyapunov_decrease,
)

SIMULATION = [second_order_matrix([10], [15]), second_order_matrix([40], [50])]
HARDWARE = [second_order_matrix([5], [8]), second_order_matrix([20], [25])]


@pytest.mark.parametrize("modes", [SIMULATION, HARDWARE])
def test_the_papers_P_is_a_common_lyapunov_function(modes):
    assert is_common_lyapunov(PAPER_LYAPUNOV, modes)
    # It does not satisfy "= -I" as printed; the decrease is far stronger.
    assert lyapunov_decrease(PAPER_LYAPUNOV, modes[0]) < -100


def test_the_printed_positive_entry_matrices_admit_no_such_P():
    printed = [np.array([[0, 1], [10, 15]]), np.array([[0, 1], [40, 50]])]
    assert not is_common_lyapunov(PAPER_LYAPUNOV, printed)


@pytest.mark.parametrize("modes", [SIMULATION, HARDWARE])
def test_sdp_finds_a_common_lyapunov_function(modes):
    P = common_lyapunov_function(modes)
    assert is_common_lyapunov(P, modes)
    for A in modes:
        assert lyapunov_decrease(P, A) <= -1 + 1e-6


def test_sdp_reports_when_none_exists():
    # Two Hurwitz matrices with A1·A2 having a negative real eigenvalue: no CQLF
    # (Shorten and Narendra's 2x2 criterion).
    A1 = np.array([[-0.1, 1.0], [-10.0, -0.1]])
    A2 = np.array([[-0.1, 10.0], [-1.0, -0.1]])
    assert np.any(np.isclose(np.linalg.eigvals(A1 @ A2).imag, 0) & (np.linalg.eigvals(A1 @ A2).real < 0))
    with pytest.raises(NoCommonLyapunovError):
        common_lyapunov_function([A1, A2])
