"""Safe admittance control by reference trajectory shaping, as Drake systems.

The controller is that of Paul, Dey and Kar, "Safety in Admittance Control
using Reference Trajectory Shaping": a switched model-reference admittance
controller whose reference model switches from a compliant to a stiff mode
(eq.refmodels) by an invariance-control construction (eq.Phidef), with an
adaptive gain (eq.Kuplaw) and a disturbance envelope (eq.errorbound).
"""

from safeadmit_drake.errors import ScenarioError

__all__ = ["ScenarioError"]
__version__ = "0.1.0"
