"""Per-mode adaptive feedback gain of the switched MRAC (eq.Kuplaw)."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from safeadmit_drake.laws.adaptive import adaptation_matrix
from safeadmit_drake.laws.compiled_adaptive import applied_gain, gain_rates

GAIN_INITIALIZATIONS = ("nominal", "zero")


class AdaptiveGain(LeafSystem):
    """Gain estimates ``K_1, K_2`` (each m × 2m) with ``u_c = K_p E + f_ext``.

    Only the estimate of the active mode integrates
    ``K̇ = -Γ B_aᵀ 𝒫 e_a Eᵀ`` (eq.Kuplaw), row by row: row ``i`` belongs to
    axis ``i`` and follows that axis's mode ``p_i``; the inactive rows are
    frozen (:func:`~safeadmit_drake.laws.adaptive.switched_gain_rates`). The
    applied gain takes row ``i`` from ``K_{p_i}``. Both are compiled laws
    (:mod:`safeadmit_drake.laws.compiled_adaptive`).

    Input ports: ``task_state`` E (2m), ``reference_state`` E_r (2m),
    ``mode`` p (m).
    Output ports: ``gain`` applied K, row-major (m·2m); ``gain_estimates``
    ``[K_1, K_2]`` row-major (2·m·2m).

    Parameters
    ----------
    initial_estimates : ndarray, shape (2, m, 2m)
        Default ``K_1(0), K_2(0)`` (e.g. the matching gains ``K_p*``).
    adaptation_rate : array_like, shape (m,)
        Diagonal of ``Γ``.
    B_a : ndarray, shape (2m, m)
    P : ndarray, shape (2m, 2m)
        Common quadratic Lyapunov function of the reference modes.
    """

    def __init__(self, initial_estimates, adaptation_rate, B_a, P):
        super().__init__()
        K0 = np.asarray(initial_estimates, dtype=float)
        _, m, n = K0.shape
        self._shape = K0.shape
        self._adaptation = adaptation_matrix(adaptation_rate, np.asarray(B_a), np.asarray(P))
        self._E = self.DeclareVectorInputPort("task_state", n)
        self._E_r = self.DeclareVectorInputPort("reference_state", n)
        self._mode = self.DeclareVectorInputPort("mode", m)
        state_index = self.DeclareContinuousState(BasicVector(K0.ravel()))
        self.DeclareVectorOutputPort(
            "gain",
            m * n,
            self._calc_gain,
            prerequisites_of_calc={self.xc_ticket(), self._mode.ticket()},
        )
        self.DeclareStateOutputPort("gain_estimates", state_index)

    def estimates(self, context):
        """``[K_1, K_2]`` as an array (2, m, 2m)."""
        return context.get_continuous_state_vector().CopyToVector().reshape(self._shape)

    def _calc_gain(self, context, output):
        K = context.get_continuous_state_vector().CopyToVector()
        output.SetFromVector(applied_gain(K, self._mode.Eval(context)))

    def DoCalcTimeDerivatives(self, context, derivatives):
        E, E_r, mode = self._E.Eval(context), self._E_r.Eval(context), self._mode.Eval(context)
        rates = gain_rates(self._adaptation, E, E_r, mode)
        derivatives.get_mutable_vector().SetFromVector(rates)
