import numpy as np
import pytest

from safeadmit_drake.laws.adaptive import adaptation_matrix, per_axis_lyapunov
from safeadmit_drake.laws.admittance import admittance_matrices
from safeadmit_drake.laws.lyapunov import PAPER_LYAPUNOV
from safeadmit_drake.systems.adaptive_gain import AdaptiveGain

_, B_A = admittance_matrices([1, 1], [15, 15], [10, 10])
P = per_axis_lyapunov(PAPER_LYAPUNOV, 2)
GAMMA = np.array([10.0, 8.0])
K_STAR = np.stack([np.zeros((2, 4)), np.hstack([-30 * np.eye(2), -35 * np.eye(2)])])


def _context(system, E, E_r, mode):
    context = system.CreateDefaultContext()
    system.GetInputPort("task_state").FixValue(context, E)
    system.GetInputPort("reference_state").FixValue(context, E_r)
    system.GetInputPort("mode").FixValue(context, mode)
    return context


def test_default_state_is_the_initial_estimates():
    system = AdaptiveGain(K_STAR, GAMMA, B_A, P)
    context = _context(system, np.zeros(4), np.zeros(4), [1.0, 1.0])
    np.testing.assert_array_equal(system.estimates(context), K_STAR)
    np.testing.assert_array_equal(system.GetOutputPort("gain_estimates").Eval(context), K_STAR.ravel())


@pytest.mark.parametrize("mode", [[1.0, 1.0], [2.0, 1.0], [1.0, 2.0], [2.0, 2.0]])
def test_gain_output_takes_each_row_from_its_mode(mode):
    system = AdaptiveGain(K_STAR, GAMMA, B_A, P)
    context = _context(system, np.zeros(4), np.zeros(4), mode)
    K = system.GetOutputPort("gain").Eval(context).reshape(2, 4)
    for i in range(2):
        np.testing.assert_array_equal(K[i], K_STAR[int(mode[i]) - 1, i])


@pytest.mark.parametrize("mode", [[1.0, 1.0], [2.0, 1.0]])
def test_only_the_active_modes_rows_integrate_the_law(mode):
    system = AdaptiveGain(K_STAR, GAMMA, B_A, P)
    E = np.array([0.1, -0.05, 0.3, 0.2])
    E_r = np.array([0.09, -0.04, 0.25, 0.1])
    context = _context(system, E, E_r, mode)
    rates = system.EvalTimeDerivatives(context).CopyToVector().reshape(2, 2, 4)
    law = -np.outer(adaptation_matrix(GAMMA, B_A, P) @ (E - E_r), E)  # eq.Kuplaw
    for i in range(2):
        active = int(mode[i]) - 1
        np.testing.assert_allclose(rates[active, i], law[i])
        np.testing.assert_array_equal(rates[1 - active, i], 0.0)
    assert np.any(law != 0)
