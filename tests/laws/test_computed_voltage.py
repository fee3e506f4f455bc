import pytest

from safeadmit_drake.laws.computed_voltage import computed_voltage

J, B, A_M = 0.0023, 0.0844, 0.129


@pytest.mark.parametrize("u, omega, tau", [(0.0, 0.0, 0.0), (3.0, -0.4, 0.2), (-12.0, 2.0, -0.1)])
def test_voltage_makes_the_link_accelerate_at_the_command(u, omega, tau):
    voltage = computed_voltage(u, omega, tau, J, B, A_M)
    # eq.hardwareeq with the true torque equal to the estimate.
    acceleration = (A_M * voltage + tau - B * omega) / J
    assert acceleration == pytest.approx(u, abs=1e-12)


def test_estimation_error_adds_its_acceleration():
    voltage = computed_voltage(1.0, 0.0, 0.10, J, B, A_M)
    acceleration = (A_M * voltage + 0.11 - 0.0) / J
    assert acceleration == pytest.approx(1.0 + 0.01 / J)
