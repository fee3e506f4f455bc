import numpy as np
import pytest

from safeadmit_drake.laws.admittance import admittance_reference_acceleration
from safeadmit_drake.systems.admittance_reference import admittance_reference

MASS, DAMPING, STIFFNESS = np.array([1.0, 2.0]), np.array([15.0, 25.0]), np.array([10.0, 40.0])


def test_it_starts_at_rest_and_outputs_its_state():
    system = admittance_reference(MASS, DAMPING, STIFFNESS)
    context = system.CreateDefaultContext()
    np.testing.assert_array_equal(context.get_continuous_state_vector().CopyToVector(), np.zeros(4))
    E_m = np.array([0.03, -0.01, 0.12, 0.4])
    context.SetContinuousState(E_m)
    system.get_input_port().FixValue(context, [1.5, -0.3])
    np.testing.assert_array_equal(system.get_output_port().Eval(context), E_m)


@pytest.mark.parametrize("f", [[0.0, 0.0], [1.5, -0.3], [-4.0, 2.0]])
def test_its_derivative_is_the_plain_admittance_reference(f):
    """``ë_m = M_a⁻¹(f_ext - D_a ė_m - K_a e_m)`` (eq.admittance), to rounding."""
    system = admittance_reference(MASS, DAMPING, STIFFNESS)
    context = system.CreateDefaultContext()
    E_m = np.array([0.03, -0.01, 0.12, 0.4])
    context.SetContinuousState(E_m)
    system.get_input_port().FixValue(context, f)
    derivative = system.EvalTimeDerivatives(context).CopyToVector()
    np.testing.assert_array_equal(derivative[:2], E_m[2:])
    expected = admittance_reference_acceleration(E_m[:2], E_m[2:], np.asarray(f), MASS, DAMPING, STIFFNESS)
    np.testing.assert_allclose(derivative[2:], expected, rtol=1e-14, atol=1e-14)
