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
from dataclasses import dataclass

import numpy as np
import sympy as sp

import tsfuzzy
from tsfuzzy import DecayRate, GuaranteedCost, InputBound

from .vehicle import AUVParameters

__all__ = ['ERROR_STATES', 'SCHEDULING', 'TRUE_PARAMETERS', 'error_model', 'robust_error_model',
           'model_mismatch',
           'paper_premises', 'error_tssystem',
           'PAPER_ERROR_BOX', 'PAPER_ENVELOPE', 'tracking_error', 'feedforward',
           'input_bounds', 'design_controller', 'TrackingDesign', 'thrust_map',
           'cost_weights', 'cost_lower_bound', 'INPUT_LEVEL_SLACK']

#: Error states e = (xe, ye, psie, ue, ve, re) and scheduling symbols (u_d, v_d, r_d).
ERROR_STATES = sp.symbols('xe ye psie ue ve re')
SCHEDULING = sp.symbols('u_d v_d r_d')

#: Symbols of the vehicle's true masses and damping (m11, m22, m33, d11, d22, d33) in the
#: robust error model, where the controller knows only their ranges.
TRUE_PARAMETERS = sp.symbols('m11_t m22_t m33_t d11_t d22_t d33_t', positive=True)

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


def robust_error_model(params: AUVParameters | None = None, mass_scale=(0.8, 1.2),
                       damping_scale=(0.8, 1.2)) -> tuple[sp.Matrix, sp.Matrix, dict]:
    """``F(e, d, theta)``, ``B(theta)`` of the error dynamics of a vehicle whose true masses
    and damping ``theta`` lie in ranges, under the feed-forward of the nominal `params`.

    With the true ``m~_ii, d~_ii`` in Eq. (1) and the thrusts of Eq. (10) computed
    with the nominal ones, the error obeys ``edot = F(e, d, theta) e + B(theta) uc +
    w``: the kinematic rows of Eq. (12) unchanged; ``ue' = (m11/m~11) Fu_bar -
    (d~11/m~11) ue``, ``ve' = -(m~11/m~22) (r_d ue + (ue + u_d) re) - (d~22/m~22)
    ve``, ``re' = (m33/m~33) Fr_bar - (d~33/m~33) re``; and the parts that do not
    vanish with the error, ``w = (0, 0, 0, w_u, w_v, w_r)`` (the feed-forward's
    mismatch), are left to :func:`model_mismatch`.

    Parameters
    ----------
    params : AUVParameters, optional
        The nominal vehicle (the controller's).
    mass_scale, damping_scale : (float, float)
        Ranges of ``m~_ii / m_ii`` and ``d~_ii / d_ii``.

    Returns
    -------
    (sympy.Matrix, sympy.Matrix, dict)
        ``F``, ``B`` and the ranges ``{symbol: (lo, hi)}`` of :data:`TRUE_PARAMETERS`.

    Examples
    --------
    >>> F, B, ranges = robust_error_model()
    >>> B[3, 0], ranges[TRUE_PARAMETERS[0]]
    (215/m11_t, (172.0, 258.0))

    """
    p = AUVParameters() if params is None else params
    xe, ye, psie, ue, ve, re = ERROR_STATES
    u_d, v_d, r_d = SCHEDULING
    m11t, m22t, m33t, d11t, d22t, d33t = TRUE_PARAMETERS
    m11, m33 = (sp.nsimplify(v) for v in (p.m11, p.m33))
    F, _ = error_model(p)
    F = F.copy()
    F[3, 3] = -d11t / m11t
    F[4, 3] = -(m11t / m22t) * r_d
    F[4, 4] = -d22t / m22t
    F[4, 5] = -(m11t / m22t) * (ue + u_d)
    F[5, 5] = -d33t / m33t
    B = sp.Matrix([[0, 0], [0, 0], [0, 0], [m11 / m11t, 0], [0, 0], [0, m33 / m33t]])
    nominal = (p.m11, p.m22, p.m33, p.d11, p.d22, p.d33)
    scales = [mass_scale] * 3 + [damping_scale] * 3
    for lo, hi in scales:
        if not 0 < lo <= 1 <= hi:
            raise ValueError(f"robust_error_model: scale ranges must contain 1 and be "
                             f"positive, got {(lo, hi)}")
    ranges = {sym: (float(v * lo), float(v * hi))
              for sym, v, (lo, hi) in zip(TRUE_PARAMETERS, nominal, scales, strict=True)}
    return F, B, ranges


def model_mismatch(e: np.ndarray, ref: Mapping[str, float], true: AUVParameters,
                   params: AUVParameters) -> np.ndarray:
    """``w``: what the robust error model leaves out for a vehicle `true` flown with the
    feed-forward of the nominal `params` (:func:`robust_error_model`).

    ``w_u = [(m11 - m~11) u_d' + (d11 - d~11) u_d + (m~22 - m22) v r] / m~11``,
    ``w_v = (m11/m22 - m~11/m~22) u_d r_d + (d22/m22 - d~22/m~22) v_d``, ``w_r =
    [(m33 - m~33) r_d' + (d33 - d~33) r_d + ((m~11 - m~22) - (m11 - m22)) u v] /
    m~33``, with ``u = u_d + ue``, ``v = v_d + ve``, ``r = r_d + re`` and the
    reference's accelerations from its thrusts (Eq. 7).  Zero for the nominal vehicle.

    Parameters
    ----------
    e : array_like, shape (6,)
        Tracking error.
    ref : dict
        Reference at one time (``u_d, v_d, r_d, Fu_d, Fr_d``).
    true, params : AUVParameters
        The vehicle flown and the one the feed-forward assumes.

    Returns
    -------
    ndarray, shape (6,)

    Examples
    --------
    >>> ref = dict(u_d=5.0, v_d=0.0, r_d=0.0, Fu_d=350.0, Fr_d=0.0)
    >>> p = AUVParameters()
    >>> model_mismatch(np.zeros(6), ref, p, p).tolist()
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    """
    p, t = params, true
    ue, ve, re = np.asarray(e, dtype=float)[3:]
    u_d, v_d, r_d = (float(ref[k]) for k in ('u_d', 'v_d', 'r_d'))
    u, v, r = u_d + ue, v_d + ve, r_d + re
    m11_udot = float(ref['Fu_d']) + p.m22 * v_d * r_d - p.d11 * u_d          # m11 u_d'
    m33_rdot = float(ref['Fr_d']) + (p.m11 - p.m22) * u_d * v_d - p.d33 * r_d
    w_u = ((1 - t.m11 / p.m11) * m11_udot + (p.d11 - t.d11) * u_d
           + (t.m22 - p.m22) * v * r) / t.m11
    w_v = (p.m11 / p.m22 - t.m11 / t.m22) * u_d * r_d + (p.d22 / p.m22 - t.d22 / t.m22) * v_d
    w_r = ((1 - t.m33 / p.m33) * m33_rdot + (p.d33 - t.d33) * r_d
           + ((t.m11 - t.m22) - (p.m11 - p.m22)) * u * v) / t.m33
    return np.array([0.0, 0.0, 0.0, w_u, w_v, w_r])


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
                   premises=None, robust: tuple | None = None) -> tsfuzzy.TSSystem:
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
    robust : (mass_scale, damping_scale), optional
        Ranges of the true masses and damping over the nominal ones: the
        model of :func:`robust_error_model`, its parameters uncertain (the
        gains are scheduled on the five measured premises only).

    Returns
    -------
    tsfuzzy.TSSystem

    Examples
    --------
    >>> ts = error_tssystem()
    >>> ts.nrules, ts.common_B
    (32, True)

    """
    if robust is None:
        F, B = error_model(params)
        ranges = None
    else:
        F, B, ranges = robust_error_model(params, *robust)
    domain = {**(PAPER_ERROR_BOX if error_box is None else error_box),
              **(PAPER_ENVELOPE if envelope is None else envelope)}
    return tsfuzzy.tssys(F, B, ERROR_STATES, ['Fu_bar', 'Fr_bar'], domain,
                         premises=premises, scheduling=SCHEDULING, name='auv_error',
                         uncertain=ranges)


def tracking_error(state: np.ndarray, ref: Mapping[str, np.ndarray]) -> np.ndarray:
    """Tracking error ``e = (xe, ye, psie, ue, ve, re)`` of Eq. (8).

    The heading error is the smallest signed angle of ``psi - psi_d``, in
    ``[-pi, pi)`` (Fossen's ``ssa``): the error dynamics depend on it only
    through its sine and cosine and its rate, so a vehicle that has turned
    once more than the reference has no heading error (Eq. (8) as printed
    does not wrap it; the paper's missions never come near +-pi).

    Parameters
    ----------
    state : array_like, shape (6,) or (6, N)
        Vehicle state ``(x, y, psi, u, v, r)``.
    ref : dict
        Reference with keys ``x_d, y_d, psi_d, u_d, v_d, r_d``.

    Returns
    -------
    ndarray, shape (6,) or (6, N)

    Examples
    --------
    >>> ref = dict(x_d=0.0, y_d=0.0, psi_d=0.0, u_d=5.0, v_d=0.0, r_d=0.0)
    >>> tracking_error(np.array([1.0, 2.0, 0.0, 5.0, 0.0, 0.0]), ref).tolist()
    [1.0, 2.0, 0.0, 0.0, 0.0, 0.0]
    >>> round(float(tracking_error(np.array([0, 0, 2 * np.pi + 0.1, 5, 0, 0]), ref)[2]), 6)
    0.1

    """
    x, y, psi, u, v, r = np.asarray(state, dtype=float)
    dx, dy = x - ref['x_d'], y - ref['y_d']
    c, s = np.cos(psi), np.sin(psi)
    psie = np.mod(psi - ref['psi_d'] + np.pi, 2 * np.pi) - np.pi
    return np.array([c * dx + s * dy, -s * dx + c * dy, psie,
                     u - ref['u_d'], v - ref['v_d'], r - ref['r_d']])


def feedforward(e: np.ndarray, ref: Mapping[str, np.ndarray], uc: np.ndarray,
                params: AUVParameters) -> np.ndarray:
    """Total thrusts ``(Fu, Fr)`` of Eq. (10) from the virtual inputs ``uc``.

    ``Fu = m11 Fu_bar + Fu_d - m22 [ve (re + r_d) + v_d re]`` and
    ``Fr = m33 Fr_bar + Fr_d - (m11 - m22) [ve (ue + u_d) + v_d ue]``.

    Examples
    --------
    >>> ref = dict(u_d=5.0, v_d=0.0, r_d=0.0, Fu_d=350.0, Fr_d=0.0)
    >>> feedforward(np.zeros(6), ref, np.array([1.0, 0.0]), AUVParameters()).tolist()
    [565.0, 0.0]

    """
    p = params
    xe, ye, psie, ue, ve, re = e
    Fu = p.m11 * uc[0] + ref['Fu_d'] - p.m22 * (ve * (re + ref['r_d']) + ref['v_d'] * re)
    Fr = p.m33 * uc[1] + ref['Fr_d'] - (p.m11 - p.m22) * (ve * (ue + ref['u_d'])
                                                          + ref['v_d'] * ue)
    return np.array([Fu, Fr])


def input_bounds(params: AUVParameters, fraction: float = 0.5) -> np.ndarray:
    """Bounds on the virtual inputs from a share of the actuator limits.

    ``|Fu_bar| <= fraction Fu_max / m11`` and ``|Fr_bar| <= fraction
    Fr_max / m33``: the feedback may use `fraction` of each actuator, the
    rest is left to the feed-forward (checked on the simulation).

    Examples
    --------
    >>> [round(float(v), 3) for v in input_bounds(AUVParameters())]
    [4.651, 3.125]

    """
    if not 0 < fraction <= 1:
        raise ValueError(f"fraction must be in (0, 1], got {fraction}")
    return np.array([fraction * params.Fu_max / params.m11,
                     fraction * params.Fr_max / params.m33])


def thrust_map(params: AUVParameters,
               envelope: Mapping[str, tuple[float, float]]) -> tuple[np.ndarray, np.ndarray]:
    """The thrusts of Eq. (10) beyond the feed-forward, as an output ``z = C(d) e + D uc``
    of the error, at the vertices of the reference envelope.

    ``Fu - Fu_d = m11 Fu_bar - m22 (r_d ve + v_d re) - m22 ve re`` and ``Fr - Fr_d = m33
    Fr_bar - (m11 - m22) (u_d ve + v_d ue) - (m11 - m22) ve ue``: the part linear in the
    error is ``C(d) e + D uc`` with ``D = diag(m11, m33)`` and ``C`` linear in the
    reference velocities ``d = (u_d, v_d, r_d)``, so over the envelope's box it lies in the
    polytope of its eight vertices (:class:`tsfuzzy.OutputBound`); the products of errors
    ``ve re``, ``ve ue`` are left out.

    Parameters
    ----------
    params : AUVParameters
    envelope : dict
        Bounds of ``u_d``, ``v_d``, ``r_d``.

    Returns
    -------
    (ndarray, ndarray)
        ``C`` of shape (8, 2, 6) and ``D`` of shape (2, 2).

    Examples
    --------
    >>> env = {'u_d': (5.0, 5.0), 'v_d': (0.0, 0.0), 'r_d': (0.0, 0.0)}
    >>> C, D = thrust_map(AUVParameters(), env)
    >>> C.shape, float(C[0, 1, 4]), D.diagonal().tolist()
    ((8, 2, 6), 250.0, [215.0, 80.0])
    """
    p = params
    vertices = []
    for u_d in envelope['u_d']:
        for v_d in envelope['v_d']:
            for r_d in envelope['r_d']:
                C = np.zeros((2, 6))
                C[0, 4], C[0, 5] = -p.m22 * r_d, -p.m22 * v_d
                C[1, 4], C[1, 3] = -(p.m11 - p.m22) * u_d, -(p.m11 - p.m22) * v_d
                vertices.append(C)
    return np.array(vertices), np.diag([p.m11, p.m33])


def cost_weights(Q=None, R=None) -> tuple[np.ndarray, np.ndarray]:
    """The cost weights as arrays, the paper's ``Q = 0.1 I``, ``R = 0.03 I`` where not given.

    Parameters
    ----------
    Q : array_like, shape (6, 6), optional
    R : array_like, shape (2, 2), optional

    Returns
    -------
    (ndarray, ndarray)

    Examples
    --------
    >>> Q, R = cost_weights()
    >>> float(Q[0, 0]), float(R[1, 1])
    (0.1, 0.03)
    """
    Q = 0.1 * np.eye(6) if Q is None else np.asarray(Q, dtype=float)
    R = 0.03 * np.eye(2) if R is None else np.asarray(R, dtype=float)
    return Q, R


def cost_lower_bound(ts: tsfuzzy.TSSystem, decay: tsfuzzy.Criterion, Q, R, e0,
                     extra: tuple = (), relaxation: str = 'auto') -> float | None:
    """The certified cost bound without the input bound and any region: a lower bound of a
    design's ``eta`` (None if that design is refused or undecided).

    ``pdc(ts, decay, GuaranteedCost(Q, R, e0), *extra)``: the criteria a design adds on
    top (an input bound, a region) only remove points, so its optimum is at least this.

    Examples
    --------
    >>> ts = error_tssystem(error_box={'re': (-0.3, 0.3), 'ue': (-1.0, 1.0),
    ...                                'psie': (-0.5, 0.5)},
    ...                     envelope={'u_d': (4.9, 5.0), 'v_d': (-0.3, 0.3),
    ...                               'r_d': (-0.05, 0.05)})
    >>> e0 = [-1.0, 1.0, 0.05, -0.2, 0.0, 0.0]
    >>> eta0 = cost_lower_bound(ts, DecayRate(0.05), *cost_weights(), e0)
    >>> d = design_controller(ts, AUVParameters(), e0, mu=[7.0, 3.0], hints=False)
    >>> bool(eta0 <= d.controller.eta), d.eta_unconstrained == eta0
    (True, True)
    """
    try:
        return tsfuzzy.pdc(ts, decay, GuaranteedCost(Q, R, e0), *extra, relaxation=relaxation,
                           hints=False).eta
    except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError):
        return None


#: The input bound of :func:`design_controller` holds on the level set this many times
#: ``V(e0)`` (and the restarts'): the slack of the first level of the search it replaces
#: (``2 eta0``, ``eta0 <= V(e0)``).  On most missions the error leaves the validity box,
#: where ``V`` is not certified to decrease (with `contain_e0` or `contain` it cannot, and
#: the slack is not taken); without the slack the bound is tight at e0
#: and the feedback may exceed ``mu`` right after (measured: a 5 m/s mission on 150 m
#: radii; its error reached psie 2.6 rad without the slack, ue 1.75 m/s with it).
INPUT_LEVEL_SLACK = 2.0


@dataclass
class TrackingDesign:
    """Result of :func:`design_controller`.

    Attributes
    ----------
    controller : tsfuzzy.PDCController
        The certified controller (decay rate, cost and input bound).
    eta_unconstrained : float or None
        Cost bound of the design without the input bound (a lower bound; None if
        that design was not certified).
    level : float
        Lyapunov level on which the input bound is certified (1 for the designs of
        :func:`design_controller`: ``P`` is normalised to it).
    mu : ndarray
        Bounds on the virtual inputs.
    attempts : list of (float, str)
        Levels tried and their outcome.
    """

    controller: tsfuzzy.PDCController
    eta_unconstrained: float
    level: float
    mu: np.ndarray
    attempts: list


def design_controller(ts: tsfuzzy.TSSystem, params: AUVParameters, e0, alpha: float = 0.05,
                      Q=None, R=None, input_fraction: float = 0.5, relaxation: str = "auto",
                      contain_e0: bool = False, mu=None, hints: bool = True,
                      pole_radius: float | None = None, restarts=None,
                      contain=None) -> TrackingDesign:
    """Optimal PDC tracking controller: decay rate, guaranteed cost, input bound.

    ``pdc(ts, DecayRate(alpha), LevelCost(Q, R, e0), InputBound(mu, s e0, 1))``:
    the feedback within ``mu`` (:func:`input_bounds`, or the given `mu`, e.g.
    sized from the mission's actuator headroom by
    :func:`auv_example.sizing.size_design`) on the certified level set ``x'Px <=
    1``, which holds ``e0`` with the slack ``V(e0) <= 1 / INPUT_LEVEL_SLACK``
    (``s = sqrt(INPUT_LEVEL_SLACK)``; none beside a contained region, which keeps the
    error inside the box, where ``V`` decreases), and the cost ``J <= gamma e0'Pe0`` minimised
    with the level left to the solver (:class:`tsfuzzy.LevelCost`: one solve instead of a
    search over fixed levels of :class:`tsfuzzy.GuaranteedCost`; measured on the
    first box of a 5 m/s mission on 30 m radii: 1.5 s and eta 375, where the
    level search spent 22 s on an undecided level and certified eta 568 at the
    next).  After it, ``pdc(ts, DecayRate(alpha), GuaranteedCost(Q, R, e0))``
    gives the cost bound ``eta0`` without the input bound (a lower bound,
    reported).  Defaults ``Q = 0.1 I``, ``R = 0.03 I`` (the paper's weights).
    With `contain_e0`, ``RegionContains(e0, 1)`` is added too, so that the
    certified region contains ``e0`` (an a-priori guarantee, at a price in
    cost and feasibility); `contain` (shape (N, 6)) names the points
    instead (``auv_example.sizing.prove_mission``: ``e0`` and the junction
    jumps over their budgets).  `hints` is passed to the design from ``e0`` (what
    would work, if it is refused).  With `pole_radius`,
    ``PoleRegion(radius=pole_radius)`` joins every design: the closed-loop
    eigenvalues of every rule lie in that disk, which bounds the gains'
    aggressiveness (tsfuzzy's cure for high-gain designs).

    `restarts` (shape (N, 6)) are errors the trajectory starts again from,
    e.g. the jumps of the reference at its junctions
    (:func:`auv_example.reference.junction_jumps`: with the error settled
    before a junction, the error right after it is the jump).  The input
    bound then covers them too, ``InputBound(mu, [e0, restarts], 1)``,
    so that the feedback stays within ``mu`` after every junction and not
    only from ``e0``; if that design is refused, it is made again with ``e0``
    alone (``attempts`` says so).  The input bound from ``e0`` is first decided
    without the cost, then the one with the restarts: one phase-I solve each of the
    very LMIs the design solves, the slack included (:func:`tsfuzzy.is_feasible`;
    LevelCost never changes feasibility), so a refusal is the solver's verified proof
    that no cost admits the design, in about a second where the design with the cost
    takes several to refuse (measured: 2 s against 8 s on a grown box of a 5 m/s
    mission; 5-9 s per box on the model ship's 0.2 m/s grid mission), and a box
    refused from ``e0`` costs one solve.  A problem undecided without the cost is not
    tried with it (CertificateError: measured on the model ship with a pole disk, the
    designs with the cost on such boxes ended undecided after 15-20 s each).

    Returns
    -------
    TrackingDesign

    Raises
    ------
    tsfuzzy.InfeasibleError
        If every design is proven infeasible (the message lists them).
    tsfuzzy.CertificateError
        If one is undecided and none certified.
    """
    Q, R = cost_weights(Q, R)
    e0 = np.asarray(e0, dtype=float)
    mu = input_bounds(params, input_fraction) if mu is None else np.asarray(mu, dtype=float)
    decay = DecayRate(alpha)
    region = () if not pole_radius else (tsfuzzy.PoleRegion(radius=pole_radius),)
    inside = e0 if contain is None and contain_e0 else contain
    extra = region + (() if inside is None else (tsfuzzy.RegionContains(inside, 1.0),))
    covered = [('e0 and restarts', np.vstack([e0, restarts]))] if restarts is not None and \
        np.size(restarts) else []
    reach = 1.0 if inside is not None else np.sqrt(INPUT_LEVEL_SLACK)

    def without_cost(points, what: str) -> None:
        """Raise unless the design without the cost is feasible (one phase-I solve of the
        LMIs the design solves, the slack `reach` included)."""
        found = tsfuzzy.is_feasible(ts, decay, InputBound(mu, reach * points, 1.0), *extra,
                                    relaxation=relaxation)
        if found is False:
            raise tsfuzzy.InfeasibleError(
                f"no input-bounded design at DecayRate({alpha:.4g}) with the feedback within "
                f"mu = {mu} from {what}: proven infeasible without the cost (one phase-I "
                "solve), so at every level and with any cost; try a smaller error box, a "
                "smaller initial error, a smaller decay rate or a larger input_fraction")
        if found is None:
            raise tsfuzzy.CertificateError(
                f"the design at DecayRate({alpha:.4g}) with the feedback within mu = {mu} from "
                f"{what} is undecided even without the cost (the box is at the boundary of "
                "feasibility): not tried with it; try a smaller error box or decay rate")

    def attempt(item):
        what, points = item
        if what != 'e0':
            without_cost(points, what)
        return tsfuzzy.pdc(ts, decay, tsfuzzy.LevelCost(Q, R, e0),
                           InputBound(mu, reach * points, 1.0), *extra,
                           relaxation=relaxation, hints=hints and what == 'e0')

    without_cost(e0, 'e0')
    run = tsfuzzy.first_certified(covered + [('e0', e0)], attempt)
    attempts = [(1.0, ("certified" if not isinstance(out, BaseException) else
                       type(out).__name__) + f" (input bound from {what})")
                for (what, _), out in run.tried]
    if run.found:
        return TrackingDesign(run.value, cost_lower_bound(ts, decay, Q, R, e0, region,
                                                          relaxation), 1.0, mu, attempts)
    errors = [out for _, out in run.tried]
    message = (f"no input-bounded design at DecayRate({alpha:.4g}) with the feedback within "
               f"mu = {mu}: {'; '.join(a for _, a in attempts)}; try a smaller error box, a "
               "smaller initial error, a smaller decay rate or a larger input_fraction. Last: "
               f"{errors[-1]}")
    if all(isinstance(err, tsfuzzy.InfeasibleError) for err in errors):
        raise tsfuzzy.InfeasibleError(message, errors[-1].certificate) from errors[-1]
    raise tsfuzzy.CertificateError(message) from errors[-1]
