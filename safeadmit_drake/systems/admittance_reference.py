"""The baselines' plain admittance reference as Drake's C++ ``LinearSystem`` (eq.admittance).

``M_a ë_m + D_a ė_m + K_a e_m = f_ext`` (eq.admittance with ``u_c = f_ext``)
in the state ``E_m = [e_m; ė_m]``: ``Ė_m = A_a E_m + B_a f_ext`` with the
``A_a, B_a`` of eq.sysmatrix, and the output ``E_m`` itself. Being linear
and time-invariant, it needs no Python at an evaluation of the diagram.
"""

import numpy as np
from pydrake.systems.primitives import LinearSystem

from safeadmit_drake.laws.admittance import admittance_matrices


def admittance_reference(virtual_mass, damping, stiffness):
    """The ``LinearSystem`` of the plain admittance reference, from ``E_m(0) = 0``.

    Its input port (``u0``) takes ``f_ext`` (m), its output port (``y0``)
    gives ``E_m`` (2m).

    Parameters
    ----------
    virtual_mass, damping, stiffness : array_like, shape (m,)
        Diagonals of ``M_a``, ``D_a``, ``K_a``.
    """
    A, B = admittance_matrices(virtual_mass, damping, stiffness)
    size, inputs = B.shape
    return LinearSystem(A, B, np.eye(size), np.zeros((size, inputs)))
