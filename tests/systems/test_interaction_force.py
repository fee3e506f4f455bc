import numpy as np
import pytest

from safeadmit_drake.laws.force_profiles import paper_force
from safeadmit_drake.systems.interaction_force import InteractionForce


def _output_at(system, t):
    context = system.CreateDefaultContext()
    context.SetTime(t)
    return system.GetOutputPort("interaction_force").Eval(context)


@pytest.mark.parametrize("profile", ["paper-smooth", "paper-literal"])
@pytest.mark.parametrize("t", [0.0, 10.2, 10.999, 15.0, 20.4, 21.0, 29.0])
def test_named_profiles_through_the_port(profile, t):
    system = InteractionForce([1.0, 0.0], profile)
    np.testing.assert_allclose(_output_at(system, t), paper_force(t, [1.0, 0.0], profile))


def test_custom_callable_profile():
    system = InteractionForce([0.0, 0.0], lambda t: np.array([t, -t]))
    np.testing.assert_allclose(_output_at(system, 2.5), [2.5, -2.5])


def test_table_profile():
    system = InteractionForce.from_table([0.0, 2.0], [[0.0, 1.0], [4.0, 1.0]])
    np.testing.assert_allclose(_output_at(system, 1.0), [2.0, 1.0])


def test_output_depends_on_time_only():
    system = InteractionForce([1.0, 0.0])
    port = system.GetOutputPort("interaction_force")
    assert system.num_input_ports() == 0
    assert port.size() == 2


def test_unknown_profile_is_rejected():
    with pytest.raises(ValueError, match="unknown force profile"):
        InteractionForce([1.0, 0.0], "paper-bumpy")
