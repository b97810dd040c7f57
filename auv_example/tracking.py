# tracking.py - AUV tracking error, feed-forward and its TS model (Eqs. 8-13)
"""Tracking-error dynamics of the AUV as a Takagi-Sugeno model.

With the error of Eq. (8) and the feed-forward of Eq. (10), the error obeys
``edot = F(e, d) e + B uc`` (Eqs. 11-13), where the reference velocities
``d = (u_d, v_d, r_d)`` are scheduling signals.  :func:`error_model` writes
F and B once in sympy; :func:`error_tssystem` turns them into a
:class:`tsfuzzy.TSSystem` by sector nonlinearity.

"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import sympy as sp

import tsfuzzy

from .vehicle import AUVParameters

__all__ = ['ERROR_STATES', 'SCHEDULING', 'error_model', 'paper_premises', 'error_tssystem',
           'PAPER_ERROR_BOX', 'PAPER_ENVELOPE']

#: Error states e = (xe, ye, psie, ue, ve, re) and scheduling symbols (u_d, v_d, r_d).
ERROR_STATES = sp.symbols('xe ye psie ue ve re')
SCHEDULING = sp.symbols('u_d v_d r_d')

#: The error box printed in the paper (Sec. 2.5): re, ue, psie.
PAPER_ERROR_BOX = {'re': (-1.5, 1.5), 'ue': (-10.0, 10.0), 'psie': (-np.pi / 4, np.pi / 4)}
#: The reference envelope printed in the paper (Sec. 2.5).
PAPER_ENVELOPE = {'u_d': (5.0, 5.1333), 'v_d': (-0.2699, 0.2678), 'r_d': (-0.2772, 0.2830)}


def error_model(params: AUVParameters | None = None) -> tuple[sp.Matrix, sp.Matrix]:
    """Symbolic ``F(e, d)`` and ``B`` of the error dynamics (Eqs. 12-13).

    Examples
    --------
    >>> F, B = error_model()
    >>> F.shape, B.shape
    ((6, 6), (6, 2))

    """
    p = AUVParameters() if params is None else params
    xe, ye, psie, ue, ve, re = ERROR_STATES
    u_d, v_d, r_d = SCHEDULING
    m11, m22, m33 = (sp.nsimplify(v) for v in (p.m11, p.m22, p.m33))
    d11, d22, d33 = (sp.nsimplify(v) for v in (p.d11, p.d22, p.d33))
    c = (1 - sp.cos(psie)) / psie
    s = sp.sin(psie) / psie
    F = sp.Matrix([
        [0, re + r_d, c * u_d - s * v_d, 1, 0, 0],
        [-(re + r_d), 0, c * v_d + s * u_d, 0, 1, 0],
        [0, 0, 0, 0, 0, 1],
        [0, 0, 0, -d11 / m11, 0, 0],
        [0, 0, 0, -(m11 / m22) * r_d, -d22 / m22, -(m11 / m22) * (ue + u_d)],
        [0, 0, 0, 0, 0, -d33 / m33],
    ])
    B = sp.Matrix([[0, 0], [0, 0], [0, 0], [1, 0], [0, 0], [0, 1]])
    return F, B


def paper_premises() -> list[sp.Expr]:
    """The paper's premises z1..z5 (Sec. 2.5) in the symbols of this module."""
    xe, ye, psie, ue, ve, re = ERROR_STATES
    u_d, v_d, r_d = SCHEDULING
    c = (1 - sp.cos(psie)) / psie
    s = sp.sin(psie) / psie
    return [re + r_d, c * u_d - s * v_d, c * v_d + s * u_d, r_d, ue + u_d]


def error_tssystem(params: AUVParameters | None = None,
                   error_box: Mapping[str, tuple[float, float]] | None = None,
                   envelope: Mapping[str, tuple[float, float]] | None = None,
                   premises=None) -> tsfuzzy.TSSystem:
    """The error dynamics as a TS model with ``u_d, v_d, r_d`` as scheduling.

    Parameters
    ----------
    params : AUVParameters, optional
        Vehicle parameters.
    error_box : dict, optional
        Bounds of ``re``, ``ue`` and ``psie`` (default: the paper's box).
    envelope : dict, optional
        Bounds of ``u_d``, ``v_d``, ``r_d`` (default: the paper's envelope).
    premises : list, optional
        Premises to use (default: detected automatically; five, as the paper's).

    Returns
    -------
    tsfuzzy.TSSystem

    Examples
    --------
    >>> ts = error_tssystem()
    >>> ts.nrules, ts.common_B
    (32, True)

    """
    F, B = error_model(params)
    domain = {**(PAPER_ERROR_BOX if error_box is None else error_box),
              **(PAPER_ENVELOPE if envelope is None else envelope)}
    return tsfuzzy.tssys(F, B, ERROR_STATES, ['Fu_bar', 'Fr_bar'], domain,
                         premises=premises, scheduling=SCHEDULING, name='auv_error')
