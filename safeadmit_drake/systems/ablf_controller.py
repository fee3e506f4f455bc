"""ABLF baseline controller: barrier-Lyapunov backstepping on a clipped reference."""

import numpy as np

from safeadmit_drake.laws.ablf import ablf_command
from safeadmit_drake.systems.baseline_controller import ReferenceTrackingController


class AblfController(ReferenceTrackingController):
    """Time-varying asymmetric BLF backstepping (Tee, Yan and Li 2010, reconstructed).

    The plain admittance reference ``ξ_m`` is soft-clipped (C²) into
    ``|ξ_r| < k_c(t) - margin``, so the barrier
    distances ``k_a, k_b`` stay above ``margin``; the law of
    :func:`~safeadmit_drake.laws.ablf.ablf_command` then keeps
    ``-k_a < ξ - ξ_r < k_b``, i.e. ``|ξ| < k_c``. ``z₁`` is clipped inside the
    barrier's domain, so the output is finite for every state.

    Ports and state as :class:`ReferenceTrackingController`, plus output ports
    ``barrier_argument`` ``z₁/k`` per axis (m, unclipped) and ``clip_count``
    (m), the number of simulator steps that began with ``z₁`` clipped
    (discrete state, updated at every step).

    Parameters
    ----------
    task_model, virtual_mass, damping, stiffness, desired_position, bound
        As :class:`ReferenceTrackingController`.
    kappa1, kappa2, beta : float
        Gains ``κ₁, κ₂`` and ``β`` of the law.
    margin : float
        Distance kept between the clipped reference and the box.
    band : float
        Band ``w`` of the soft clip.
    clip : float
        Fraction of ``k_a, k_b`` at which ``z₁`` is clipped.
    """

    def __init__(
        self,
        task_model,
        virtual_mass,
        damping,
        stiffness,
        desired_position,
        bound,
        kappa1,
        kappa2,
        beta,
        margin,
        band,
        clip=0.999,
    ):
        def clip_bound(t):
            k, k_dot, k_ddot = bound.evaluate(t)
            return k - margin, k_dot, k_ddot

        super().__init__(
            task_model,
            virtual_mass,
            damping,
            stiffness,
            desired_position,
            bound,
            clip_bound=clip_bound,
            clip_band=band,
        )
        self._gains = (float(kappa1), float(kappa2), float(beta))
        self._clip = float(clip)
        self._terms = self._declare_cache("ablf_terms", self._calc_terms, (), [self.all_sources_ticket()])
        self.DeclareVectorOutputPort(
            "barrier_argument",
            self._m,
            lambda context, output: output.SetFromVector(self._terms.Eval(context).barrier_argument),
            prerequisites_of_calc={self.all_sources_ticket()},
        )
        self._declare_clip_counter(lambda context: self._terms.Eval(context).clipped)

    def _calc_terms(self, context):
        kin = self._kinematics(context)
        xi_r, xi_r_dot, xi_r_ddot = self._reference.Eval(context)
        k, k_dot, k_ddot = self._bound.evaluate(context.get_time())
        return ablf_command(
            kin.position, kin.velocity, xi_r, xi_r_dot, xi_r_ddot, k, k_dot, k_ddot, *self._gains, self._clip
        )

    def _calc_command(self, context, kin, f):
        return np.asarray(self._terms.Eval(context).u)
