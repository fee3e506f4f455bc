"""SafeBoxDrawer through its port: what it sends to Meshcat at a publish."""

import msgpack
import numpy as np
import pytest
from pydrake.geometry import Meshcat, MeshcatParams

from safeadmit_drake.laws.box_bound import BoxBound
from safeadmit_drake.visualization import SafeBoxDrawer

BOUND = BoxBound.from_lists([0.25, 0.35], [0.01, 0.0], [-0.75, 0.0], [0.0, 0.0])


@pytest.fixture(scope="module")
def meshcat():
    return Meshcat(MeshcatParams(host="localhost"))


def _publish(meshcat, t, reference_state):
    drawer = SafeBoxDrawer(meshcat, BOUND, [0.1, 0.2], 0.015, True, 0.05)
    context = drawer.CreateDefaultContext()
    context.SetTime(t)
    drawer.GetInputPort("reference_state").FixValue(context, reference_state)
    drawer.ForcedPublish(context)


@pytest.mark.parametrize("t", [0.0, 2.0, 7.5])
def test_box_and_reference_limit_scale_with_the_bound(meshcat, t):
    _publish(meshcat, t, np.zeros(4))
    k, _, _ = BOUND.evaluate(t)
    bound = msgpack.unpackb(meshcat._GetPackedProperty("/safe_box/bound", "scale"))
    limit = msgpack.unpackb(meshcat._GetPackedProperty("/safe_box/reference_limit", "scale"))
    np.testing.assert_allclose(bound["value"], [k[0], k[1], 1.0])
    np.testing.assert_allclose(limit["value"], [k[0] - 0.015, k[1] - 0.015, 1.0])
    # The bound varies, so its smallest and largest boxes are drawn too.
    assert meshcat.HasPath("/safe_box/smallest") and meshcat.HasPath("/safe_box/largest")


def test_reference_point_is_drawn_at_xi_r(meshcat):
    _publish(meshcat, 1.0, np.array([0.05, -0.02, 0.3, 0.0]))
    transform = msgpack.unpackb(meshcat._GetPackedTransform("/safe_box/reference"))["matrix"]
    np.testing.assert_allclose(transform[12:14], [0.15, 0.18])
