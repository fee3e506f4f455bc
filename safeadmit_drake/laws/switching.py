"""Mode switching of the switched reference model (eq.indicatorfn).

Each task axis ``i`` has a mode ``p_i ∈ {1, 2}``: 1 compliant (``A_1``),
2 stiff (``A_2``) in eq.refmodels. The reference is held in the shrunken
box ``|ξ_ri| ≤ η̄_i(t) = k_ci(t) - D̄`` by switching on the invariance
function Φ of eq.Phidef (the paper's Φ_1 and set G_1 of eq.invariancefunc).
A law is read through its *guard* ``g``, a scalar per axis: mode 1 is left
when ``g`` rises through zero, mode 2 when ``g`` falls to zero or below
(:meth:`SwitchingLaw.next_mode` says on which side ``g = 0`` lies). The
continuous reference model locates those crossings in time (witness
functions on :meth:`SwitchingLaw.guard`); the sampled controller applies
:meth:`SwitchingLaw.next_mode` at its samples.
"""

import dataclasses

from safeadmit_drake.laws.invariance import (
    axis_invariance_value,
    box_axis_terms,
    literal_indicator_value,
)

SWITCHING_LAWS = ("hysteresis", "literal", "off")
"""Names of the switching laws, see :class:`SwitchingLaw`."""


@dataclasses.dataclass(frozen=True)
class SwitchingLaw:
    """One of the switching laws of eq.indicatorfn, with its parameter.

    ``hysteresis`` (the default)
        The invariance-control reading of eq.indicatorfn with hysteresis
        ``ε > 0``: enter mode 2 when ``Φ_max ≥ 0``, return to mode 1 when
        ``Φ_max ≤ -ε``. Guard ``g = Φ_max`` in mode 1, ``Φ_max + ε`` in
        mode 2. Free of Zeno chattering.
    ``literal``
        eq.indicatorfn as printed: mode 1 exactly while ``Φ ≤ 0`` and
        ``ḣ ≤ 0`` for the nearer constraint. Guard ``g = max(Φ, ḣ)`` of that
        constraint (:func:`~safeadmit_drake.laws.invariance.literal_indicator_value`),
        whatever the mode. It chatters wherever ``ḣ`` changes sign.
    ``off``
        Mode 1 always (the plain admittance reference, no safety layer).

    Parameters
    ----------
    name : {"hysteresis", "literal", "off"}
    hysteresis : float
        ``ε`` of the hysteresis law.

    Raises
    ------
    ValueError
        On an unknown ``name``.
    """

    name: str = "hysteresis"
    hysteresis: float = 1e-3

    def __post_init__(self):
        if self.name not in SWITCHING_LAWS:
            raise ValueError(f"unknown switching law {self.name!r}")
        object.__setattr__(self, "hysteresis", float(self.hysteresis))

    @property
    def switches(self):
        """Whether the law ever leaves mode 1 (every law but ``off``)."""
        return self.name != "off"

    def guard(self, mode, upper, lower, phi=None):
        """Guard ``g`` of one axis in ``mode`` (see the class docstring).

        Parameters
        ----------
        mode : int
            Current mode ``p_i`` (1 or 2).
        upper, lower : tuple of float
            ``(h, ḣ, γ)`` of the axis's upper and lower reference constraints
            (:meth:`ReferenceBox.axis_terms`).
        phi : float, optional
            ``Φ_max`` of these terms, if already computed.

        Returns
        -------
        float
            May be ``+inf`` where Φ is (no braking possible).
        """
        if self.name == "literal":
            return literal_indicator_value(upper, lower)
        if phi is None:
            phi = axis_invariance_value(upper, lower)
        return phi if mode == 1 else phi + self.hysteresis

    def next_mode(self, mode, guard):
        """Mode of the axis after the law, from its current ``mode`` and ``guard``.

        ``off`` stays in 1; ``literal`` is 1 exactly while ``g ≤ 0``;
        ``hysteresis`` enters 2 at ``g = Φ_max ≥ 0`` and returns to 1 at
        ``g = Φ_max + ε ≤ 0``.
        """
        if self.name == "off":
            return 1
        if self.name == "literal" or mode == 2:
            return 1 if guard <= 0.0 else 2
        return 2 if guard >= 0.0 else 1


@dataclasses.dataclass(frozen=True)
class ReferenceBox:
    """The shrunken box ``|ξ_ri| ≤ k_ci(t) - D̄`` the reference is held in.

    Holds what the guards need besides the reference state and the force;
    build it with :meth:`from_arrays`.

    Attributes
    ----------
    bound : BoxBound
        ``k_c(t)`` per axis.
    envelope : float
        ``D̄`` of eq.errorset.
    axes : tuple of tuple of float
        Per axis ``(M_a⁻¹, k_2, ξ_d)`` as Python floats (the fast scalar
        path): ``B_a``'s lower diagonal entry, the magnitude of ``A_2``'s
        stiffness, which sets the braking ``γ`` (eq.A2cond), and the desired
        position (constant).
    """

    bound: object
    envelope: float
    axes: tuple

    @classmethod
    def from_arrays(cls, bound, envelope, stiff_stiffness, virtual_mass, desired_position):
        """Build from arrays of shape (m,); ``virtual_mass`` is the diagonal of ``M_a``."""
        axes = zip(
            (1.0 / float(M) for M in virtual_mass),
            (float(k) for k in stiff_stiffness),
            (float(xi) for xi in desired_position),
            strict=True,
        )
        return cls(bound, float(envelope), tuple(axes))

    def axis_terms(self, t, i, e_r, e_r_dot, force):
        """Upper and lower ``(h, ḣ, γ)`` of axis ``i`` at time ``t`` (``box_axis_terms``).

        ``e_r``, ``e_r_dot`` and ``force`` are the axis's reference error,
        its rate and ``f_ext,i``.
        """
        inv_mass, stiffness, xi_d = self.axes[i]
        k, k_dot, k_ddot = self.bound.evaluate_axis(t, i)
        eta = k - self.envelope
        return box_axis_terms(e_r, e_r_dot, inv_mass * force, stiffness, xi_d, eta, k_dot, k_ddot)
