# tsmodel.py - Takagi-Sugeno systems built by sector nonlinearity
"""Takagi-Sugeno (TS) fuzzy models as python-control systems.

A model ``xdot = A(x, s) x + B(x, s) u`` whose matrices are affine in
bounded premises ``z_1..z_q`` is written exactly, inside its validity box, as
the convex blend ``xdot = sum_k w_k(z) (A_k x + B_k u)`` of ``r = 2**q``
vertex models (sector nonlinearity).  :class:`TSSystem` holds the vertex
matrices and the premises, evaluates the rule weights, checks exactness
against the symbolic model, and is a :class:`control.NonlinearIOSystem`
whose dynamics are the blended model.

Rule order: rule ``k`` takes, for premise ``i`` (0-based), the upper bound
if bit ``q - 1 - i`` of ``k`` is set and the lower bound otherwise; premise 0
is the most significant bit, so rule 0 takes every lower bound and rule
``r - 1`` every upper bound.

"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import NamedTuple

import control
import numpy as np
import sympy as sp

from .premise import Premise, as_domain
from .sector import (  # noqa: F401  (rule_ends, MAX_PREMISES: the old import path)
    MAX_PREMISES,
    as_symbols,
    as_sympy_matrix,
    check_rule_count,
    evaluate_matrix,
    factor_vector_field,
    rule_ends,
    sector_model,
    shifted_vector_field,
)

__all__ = ['TSSystem', 'tssys', 'ExactnessCheck']


class ExactnessCheck(NamedTuple):
    """Largest entrywise errors of the blended TS matrices over samples.

    Examples
    --------
    >>> ExactnessCheck(1e-15, 0.0, 100).A
    1e-15
    """

    A: float
    B: float
    samples: int


class TSSystem(control.NonlinearIOSystem):
    """Takagi-Sugeno fuzzy system ``xdot = sum_k w_k(z) (A_k x + B_k u)``.

    Usually created with :meth:`from_sympy` (or :func:`tssys`) from a
    symbolic model, or with :meth:`from_vertices` from vertex matrices.

    Parameters
    ----------
    A : array_like, shape (r, n, n)
        Vertex state matrices.
    B : array_like, shape (r, n, m) or (n, m)
        Vertex input matrices (a single matrix means a common B).
    premises : list of Premise
        The ``q`` bounded premises, ``r = 2**q``.
    states : sequence of sympy.Symbol or str
        State symbols, in state order.
    inputs : sequence of sympy.Symbol or str
        Control input names.
    scheduling : sequence of sympy.Symbol or str, optional
        Scheduling symbols: signals known at run time (not states) that
        premises depend on.  They are inputs of the I/O system, after the
        control inputs.
    name : str, optional
        System name.
    overlap : array_like of bool, shape (r, r), optional
        ``overlap[k, m]`` is False if rules k and m can never fire together
        (used by pairwise relaxations).  Default: all pairs overlap, as for
        every sector-nonlinearity model.
    dt : float, optional
        Sampling period: 0 (the default) for ``xdot = ...``, a positive
        number for the discrete-time model ``x[k+1] = sum_k w_k (A_k x[k] +
        B_k u[k])`` (python-control's convention; every criterion then takes
        its discrete form).
    uncertain : dict, optional
        ``{parameter: (lo, hi)}``: parameters known only by their range.  A
        premise that depends on one is *unmeasured*: the controller cannot
        evaluate it, so designs schedule their gains on the measured
        premises only and hold for every parameter value in the range.
    polytope : int, optional
        Number ``N`` of vertices of a polytopic uncertainty (default 1,
        none): every rule of the premises then has ``N`` vertex models, whose
        unknown weights are any point of the simplex; ``A`` holds them
        rule-major (entry ``b N + p`` is premise rule ``b`` at vertex ``p``).

    Attributes
    ----------
    A, B : ndarray
        Vertex matrices, shapes ``(r, n, n)`` and ``(r, n, m)``.
    premises : list of Premise
    nrules : int
        Number of rules ``r``.
    states, inputs, scheduling : tuple of sympy.Symbol
    common_B : bool
        True if all ``B_k`` are equal.
    uncertain : mapping
        The uncertain parameters and their ranges (read-only).
    measured : tuple of bool
        For each premise, whether the controller can evaluate it (it does
        not depend on an uncertain parameter).
    rule_table : ndarray of int, shape (ngains, nrules // ngains)
        ``rule_table[i, v]`` is the rule of measured rule ``i`` (the product
        of the measured memberships) at vertex ``v`` of the unmeasured
        premises and the polytope; the identity column when all is measured.
    ngains : int
        Number of measured rules: the gains of a controller.

    Notes
    -----
    The I/O system has inputs ``inputs + scheduling`` and outputs equal to
    the states; the values of the uncertain parameters (and the weights
    ``uncertain_weights`` of a polytope's vertices) are its ``params``,
    the middle of each range (equal weights) by default.  Outside the
    validity box the memberships are saturated (see :class:`Premise`), so
    the dynamics are defined everywhere but exact only inside it.

    Examples
    --------
    >>> import sympy as sp
    >>> x1, x2 = sp.symbols('x1 x2')
    >>> A = sp.Matrix([[0, 1], [-1 - x1**2, -1]])
    >>> sys = TSSystem.from_sympy(A, sp.Matrix([[0], [1]]), [x1, x2], ['u'], {x1: (-1, 1)})
    >>> sys.nrules, sys.A.shape, sys.input_labels
    (2, (2, 2, 2), ['u'])

    """

    def __init__(self, A, B, premises: Sequence[Premise], states, inputs,
                 scheduling=(), name: str | None = None, overlap=None, *,
                 model: tuple[sp.Matrix, sp.Matrix] | None = None,
                 domain: Mapping | None = None, weights=None, dt: float = 0,
                 uncertain: Mapping | None = None, polytope: int = 1) -> None:
        self.states = as_symbols(states, "states")
        dt = _sampling_period(dt)
        self.inputs = as_symbols(inputs, "inputs")
        self.scheduling = as_symbols(scheduling, "scheduling")
        n, m, q = len(self.states), len(self.inputs), len(premises)
        if weights is not None and not callable(weights):
            raise TypeError(f"weights must be a callable weights(x, s), got {weights!r}")
        if weights is not None and premises:
            raise ValueError("give either premises (sector memberships) or weights=, not both")
        self._weight_fn = weights
        check_rule_count(q, n, m)
        self._uncertain = _uncertain_ranges(uncertain)
        self.polytope = _polytope_size(polytope)
        r = np.shape(A)[0] if weights is not None and np.ndim(A) == 3 else \
            2 ** q * self.polytope
        if weights is not None and r % self.polytope:
            raise ValueError(f"A holds {r} matrices, not a multiple of the polytope's "
                             f"{self.polytope} vertices")
        A = np.asarray(A, dtype=float)
        B = np.asarray(B, dtype=float)
        if B.ndim == 2:
            B = np.broadcast_to(B, (r,) + B.shape).copy()
        if A.shape != (r, n, n):
            what = "rules" if weights is not None else f"{q} premises"
            raise ValueError(f"A must have shape (r, n, n) = ({r}, {n}, {n}) for {what} "
                             f"and {n} states, got {A.shape}")
        if B.shape != (r, n, m):
            raise ValueError(f"B must have shape (r, n, m) = ({r}, {n}, {m}) or (n, m), "
                             f"got {B.shape}")
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
            raise ValueError("vertex matrices A and B must be finite")
        params = tuple(self.uncertain)
        clash = set(params) & (set(self.states) | set(self.scheduling))
        if clash:
            raise ValueError(f"{sorted(map(str, clash))} are uncertain parameters and also "
                             "states or scheduling symbols")
        known = set(self.states) | set(self.scheduling) | set(params)
        args = self.states + self.scheduling + params
        self._premise_index = []
        for z in premises:
            if not isinstance(z, Premise):
                raise TypeError(f"premises must be Premise objects, got {type(z)}")
            if z.bounds is None:
                raise ValueError(f"premise {z.name} has no bounds")
            extra = [str(s) for s in z.symbols if s not in known]
            if extra:
                raise ValueError(f"premise {z.name} uses {extra}, which are neither states "
                                 "nor scheduling symbols nor uncertain parameters")
            self._premise_index.append([args.index(s) for s in z.symbols])
        self.premises = list(premises)
        self.measured = tuple(not (set(z.symbols) & set(params)) for z in self.premises)
        self.rule_table = _rule_table(self.measured, r // self.polytope, self.polytope,
                                      weights is not None)
        self._ends = rule_ends(q)
        bounds = np.array([p.bounds for p in self.premises]).reshape(q, 2)
        self._lo, self._width = bounds[:, 0], bounds[:, 1] - bounds[:, 0]
        self.A, self.B = A, B
        self.nrules = r
        self.common_B = bool(np.allclose(B, B[:1], rtol=1e-12, atol=0.0))
        self.overlap = np.ones((r, r), bool) if overlap is None else \
            np.asarray(overlap, bool)
        if self.overlap.shape != (r, r):
            raise ValueError(f"overlap must have shape ({r}, {r}), got {self.overlap.shape}")
        self._model = model
        self._domain = None if domain is None else as_domain(domain)
        state_names = [str(s) for s in self.states]
        nominal = {str(p): 0.5 * (lo + hi) for p, (lo, hi) in self.uncertain.items()}
        if self.polytope > 1:
            nominal['uncertain_weights'] = np.full(self.polytope, 1.0 / self.polytope)
        super().__init__(
            self._ts_update, self._ts_output, name=name, states=state_names,
            inputs=[str(s) for s in self.inputs + self.scheduling], outputs=state_names,
            dt=dt, params=nominal)

    # --- construction -------------------------------------------------

    @classmethod
    def from_sympy(cls, A: sp.Matrix, B: sp.Matrix, states, inputs, domain: Mapping,
                   premises: Sequence | None = None, scheduling=(),
                   name: str | None = None, dt: float = 0,
                   uncertain: Mapping | None = None) -> TSSystem:
        """Exact TS model of ``xdot = A(x, s) x + B(x, s) u`` by sector nonlinearity
        (or of ``x[k+1] = A x[k] + B u[k]`` with a sampling period `dt`).

        Parameters
        ----------
        A : sympy.Matrix, shape (n, n)
            State matrix as a function of states and scheduling symbols.
        B : sympy.Matrix, shape (n, m)
            Input matrix.
        states : sequence of sympy.Symbol
            The ``n`` state symbols.
        inputs : sequence of sympy.Symbol or str
            The ``m`` control inputs (names only; they do not appear in A, B).
        domain : dict
            Validity box ``{symbol: (lo, hi)}``; must cover every symbol
            that appears in `A` or `B`.
        premises : list of sympy expressions or Premise, optional
            Premise variables.  If omitted, every distinct non-constant
            entry of ``[A B]`` becomes one premise, entries equal up to a
            constant factor (or an added constant) sharing one.  If given,
            every entry must be an affine function of them.  Premises
            without bounds get bounds computed over `domain`; explicit
            bounds are kept.
        scheduling : sequence of sympy.Symbol, optional
            Scheduling symbols (known at run time, bounded by `domain`).
        name : str, optional
            System name.
        dt : float, optional
            Sampling period (0, the default: continuous time; see :class:`TSSystem`).
        uncertain : dict, optional
            ``{parameter: (lo, hi)}``: symbols of `A`, `B` known only by
            their range.  The premises that depend on them are unmeasured
            (see :class:`TSSystem`); an entry ``g(x, s) p(theta)`` gets one
            premise per factor, so that ``g`` still schedules the gains.

        Returns
        -------
        TSSystem

        Raises
        ------
        ValueError
            On wrong shapes, symbols that are neither states nor scheduling
            symbols nor uncertain parameters or missing from the domain,
            unbounded premises, or an entry that is not affine in the given
            premises.

        Examples
        --------
        >>> import sympy as sp
        >>> x1, x2 = sp.symbols('x1 x2')
        >>> A = sp.Matrix([[0, 1], [sp.sin(x1) / x1, -1]])
        >>> B = sp.Matrix([[0], [1]])
        >>> sys = TSSystem.from_sympy(A, B, [x1, x2], ['u'], {x1: (-2, 2)})
        >>> sys.nrules, sys.premises[0].name
        (2, 'sin(x1)/x1')
        >>> sys.check_exact().A < 1e-12
        True

        """
        ranges = _uncertain_ranges(uncertain)
        model = sector_model(A, B, states, inputs, _with_ranges(domain, ranges), premises,
                             scheduling, tuple(ranges))
        return cls(model.A, model.B, model.premises, model.states, model.inputs,
                   model.scheduling, name=name, model=model.symbolic, domain=model.domain,
                   dt=dt, uncertain=ranges)

    @classmethod
    def from_vector_field(cls, f, states, inputs, domain: Mapping, scheduling=(),
                          premises: Sequence | None = None,
                          name: str | None = None, dt: float = 0, at=None,
                          uncertain: Mapping | None = None) -> TSSystem:
        """Exact TS model of ``xdot = f(x, s, u)``, factored as ``A(x, s) x + B(x, s) u``.

        `f` must be affine in the inputs (``B = df/du`` free of them) and
        vanish at ``x = 0, u = 0`` (the origin an equilibrium).  The drift
        is split into terms, and each term divisible by a state (``t = 0``
        where that state is 0) is written as ``(t / x_j) x_j``; among the
        valid choices, the factorization with the fewest distinct premises
        (then the fewest symbols in them) is kept: ``x1*x2`` and ``x1*x3``
        both go through ``x1``.  What no single state divides is split along
        the states, ``R(x) = sum_j [R(x_1..x_j, 0..) - R(x_1..x_j-1, 0..)]``.
        The result is handed to :meth:`from_sympy`; ``ts.factorization``
        shows ``(A, B)``.  To impose another factorization, give your own
        ``A(x), B(x)`` to :meth:`from_sympy`.

        Parameters
        ----------
        f : sympy.Matrix or sequence of sympy expressions, length n
            The vector field in the states, scheduling symbols and inputs.
        states : sequence of sympy.Symbol
        inputs : sequence of sympy.Symbol
            The input symbols used in `f`.
        domain : dict
            Validity box ``{symbol: (lo, hi)}``.
        scheduling : sequence of sympy.Symbol, optional
        premises : list, optional
            As for :meth:`from_sympy`.
        name : str, optional
        dt : float, optional
            Sampling period (0: continuous time), as for :meth:`from_sympy`;
            `f` is then the next-state map ``x[k+1] = f(x[k], u[k])``.
        at : OperatingPoint or (x_e, u_e), optional
            Build the model at this operating point: `f` is shifted to
            ``f(x_e + x, u_e + u)`` (the states and inputs of the model are
            the deviations, and `domain` bounds them).  With an
            :class:`OperatingPoint` (:func:`tsfuzzy.operating_point`) its
            high-precision states are used.
        uncertain : dict, optional
            ``{parameter: (lo, hi)}``, as for :meth:`from_sympy`.

        Returns
        -------
        TSSystem

        Raises
        ------
        ValueError
            If `f` is not affine in the inputs (naming the entry), has an
            offset at the origin above ``EQUILIBRIUM_TOL`` of its size on the
            domain (naming it and its size; smaller ones are rounding and
            are removed), or cannot be factored.

        Examples
        --------
        >>> import sympy as sp
        >>> x1, x2, u = sp.symbols('x1 x2 u')
        >>> f = [x2, -x1 + (1 - x1**2) * x2 + u]           # Van der Pol, forced
        >>> ts = TSSystem.from_vector_field(f, [x1, x2], [u], {x1: (-2, 2)})
        >>> ts.nrules, ts.factorization[0]
        (2, Matrix([
        [ 0,         1],
        [-1, 1 - x1**2]]))

        """
        if at is not None:
            f = shifted_vector_field(f, states, inputs, at)
        ranges = _uncertain_ranges(uncertain)
        A, B = factor_vector_field(f, states, inputs, tuple(scheduling) + tuple(ranges),
                                   _with_ranges(domain, ranges))
        return cls.from_sympy(A, B, states, inputs, domain, premises=premises,
                              scheduling=scheduling, name=name, dt=dt, uncertain=ranges)

    @property
    def factorization(self) -> tuple[sp.Matrix, sp.Matrix] | None:
        """The symbolic ``(A(x, s), B(x, s))`` of the model (None if built from vertices)."""
        return self._model

    @classmethod
    def from_vertices(cls, A, B, premises: Sequence[Premise] = (), states=None, inputs=None,
                      scheduling=(), name: str | None = None, overlap=None,
                      weights=None, dt: float = 0, domain: Mapping | None = None,
                      uncertain: Mapping | int | None = None) -> TSSystem:
        """TS system from vertex matrices and bounded premises.

        Parameters
        ----------
        A : array_like, shape (r, n, n)
            Vertex state matrices, in the rule order of this module.
        B : array_like, shape (r, n, m) or (n, m)
            Vertex input matrices.
        premises : list of Premise
            ``q = log2(r)`` premises with bounds (sector memberships); or
            none, with `weights`.
        states : sequence of sympy.Symbol or str, optional
            State symbols (default ``x0, x1, ...``); premises must be written
            in them and the scheduling symbols.
        inputs : sequence of str, optional
            Control input names (default ``u0, u1, ...``).
        scheduling : sequence of sympy.Symbol or str, optional
            Scheduling symbols.
        name : str, optional
            System name.
        dt : float, optional
            Sampling period (0, the default: continuous time; see :class:`TSSystem`).
        overlap : array_like of bool, shape (r, r), optional
            Which rule pairs can fire together (default: all).
        weights : callable, optional
            ``weights(x, s) -> ndarray (r,)``: the user's memberships for any
            number of rules ``r = len(A)`` (non-negative, summing to one;
            checked at every evaluation).  ``s`` is None without scheduling
            signals.  The relaxations then use this ``r``.
        domain : dict, optional
            ``{state: (lo, hi)}``: where the model holds (the validity box of
            memberships of one's own, which :func:`tsfuzzy.membership_dependent`
            partitions).
        uncertain : dict or int, optional
            ``{parameter: (lo, hi)}``: parameters the `premises` may depend on,
            known only by their range (those premises are unmeasured); or an
            int ``N``, the vertices of a polytopic uncertainty: `A` (and `B`)
            then hold ``N`` matrices per rule, rule-major (see
            :class:`TSSystem`).

        Returns
        -------
        TSSystem

        Examples
        --------
        >>> import numpy as np
        >>> def tri(x, s):                    # three triangular memberships of x0
        ...     return np.array([np.interp(x[0], [-1, 0, 1], w) for w in np.eye(3)])
        >>> A3 = np.array([[[-1.0, 1], [0, -2]], [[-1.0, 0], [1, -2]], [[-2.0, 0], [0, -1]]])
        >>> sys3 = TSSystem.from_vertices(A3, np.array([[0.0], [1]]), weights=tri)
        >>> sys3.nrules, sys3.weights([0.5, 0.0]).tolist()
        (3, [0.0, 0.5, 0.5])
        >>> z = Premise('x0', bounds=(-1, 1))
        >>> A = np.array([[[-1.0, 0], [1, -2]], [[-1.0, 1], [0, -2]]])
        >>> sys = TSSystem.from_vertices(A, np.array([[0.0], [1]]), [z])
        >>> sys.weights([0.5, 0.0]).tolist()
        [0.25, 0.75]

        A polytope of two vertices around each rule: four models, two measured rules.

        >>> Ap = np.concatenate([A[:1], A[:1] - 0.1 * np.eye(2), A[1:], A[1:] - 0.1 * np.eye(2)])
        >>> poly = TSSystem.from_vertices(Ap, np.array([[0.0], [1]]), [z], uncertain=2)
        >>> poly.nrules, poly.ngains, poly.rule_table.tolist()
        (4, 2, [[0, 1], [2, 3]])

        """
        A = np.asarray(A, dtype=float)
        B = np.asarray(B, dtype=float)
        if A.ndim != 3:
            raise ValueError(f"A must have shape (r, n, n), got {A.shape}")
        n = A.shape[1]
        m = B.shape[-1] if B.ndim >= 2 else 0
        states = [f"x{i}" for i in range(n)] if states is None else states
        inputs = [f"u{i}" for i in range(m)] if inputs is None else inputs
        polytope = 1
        if isinstance(uncertain, (int, np.integer)) and not isinstance(uncertain, bool):
            polytope, uncertain = int(uncertain), None
        return cls(A, B, premises, states, inputs, scheduling, name=name, overlap=overlap,
                   weights=weights, dt=dt, domain=domain, uncertain=uncertain,
                   polytope=polytope)

    # --- evaluation ---------------------------------------------------

    def premise_values(self, x, s=None, theta: Mapping | None = None) -> np.ndarray:
        """Premise values ``z`` at states `x` and scheduling signals `s`.

        Parameters
        ----------
        x : array_like, shape (n,), (N, n) or (n, N)
            States: one point, points as rows, or python-control's layout
            (``resp.states``, points as columns), recognised when only its
            first axis has n entries (with N = n, rows are points).
        s : array_like, shape (ns,), (N, ns) or (ns, N), optional
            Scheduling signals (required if the system has any), same rule.
        theta : dict, optional
            Values of the uncertain parameters ``{name: value}`` (default:
            :attr:`params`, the middle of each range).

        Returns
        -------
        ndarray, shape (q,) or (N, q)

        """
        values = self._theta(theta)
        if np.ndim(x) == 1 and (s is None or np.ndim(s) == 1) and \
                all(np.ndim(v) == 0 for v in values):
            return self._premises_at(self._point(x, s) + [float(v) for v in values])
        args = self._arguments(x, s)
        if values:
            try:
                cols = [np.broadcast_to(np.asarray(v, float), (args.shape[0],)) for v in values]
            except ValueError:
                raise ValueError(f"theta: values must be numbers or arrays of one per point "
                                 f"({args.shape[0]})") from None
            args = np.hstack([args, np.column_stack(cols)])
        z = np.column_stack([p(*args[:, idx].T) for p, idx in
                             zip(self.premises, self._premise_index, strict=True)]) \
            if self.premises else np.zeros((args.shape[0], 0))
        return z

    def weights(self, x, s=None, theta: Mapping | None = None) -> np.ndarray:
        """Rule weights ``w_k`` (non-negative, summing to one).

        Parameters
        ----------
        x : array_like, shape (n,), (N, n) or (n, N)
            States (see :meth:`premise_values` for the orientation rule).
        s : array_like, shape (ns,), (N, ns) or (ns, N), optional
            Scheduling signals (required if the system has any).
        theta : dict, optional
            Values of the uncertain parameters, and ``uncertain_weights``
            of a polytope's vertices (default: :attr:`params`).

        Returns
        -------
        ndarray, shape (r,) or (N, r)
            Products of the premise memberships, in rule order.

        """
        if self._weight_fn is not None:
            w = self._user_weights(x, s)
        else:
            w = self.weights_from_premises(np.atleast_2d(self.premise_values(x, s, theta)))
        if self.polytope > 1:
            vertex = self._vertex_weights(theta)
            w = (w[:, :, None] * vertex[None, None, :]).reshape(w.shape[0], -1)
        return w[0] if np.ndim(x) == 1 else w

    def measured_weights(self, x, s=None) -> np.ndarray:
        """Weights of the measured rules (``ngains`` of them): what a controller can
        evaluate, from the states and scheduling signals alone.

        The products of the memberships of the measured premises (the user's
        weights, with ``weights=``); the rule weights summed over the
        vertices of the unmeasured premises and of the polytope.  Equal to
        :meth:`weights` when every premise is measured.

        Parameters
        ----------
        x : array_like, shape (n,), (N, n) or (n, N)
        s : array_like, optional

        Returns
        -------
        ndarray, shape (ngains,) or (N, ngains)

        Examples
        --------
        >>> import sympy as sp
        >>> x, m = sp.symbols('x m')
        >>> ts = tssys(sp.Matrix([[-1 - x**2]]), sp.Matrix([[1 / m]]), [x], ['u'],
        ...            {x: (-1, 1)}, uncertain={m: (1, 2)})
        >>> ts.nrules, ts.ngains, ts.measured
        (4, 2, (True, False))
        >>> ts.measured_weights([0.5]).round(4).tolist()
        [0.75, 0.25]

        """
        if self.ngains == self.nrules:
            return self.weights(x, s)
        if self._weight_fn is not None:
            w = self._user_weights(x, s)
        else:
            args = self._arguments(x, s)
            cols = [p(*args[:, idx].T) for p, idx, known in
                    zip(self.premises, self._premise_index, self.measured, strict=True) if known]
            keep = np.flatnonzero(self.measured)
            z = np.column_stack(cols) if cols else np.zeros((args.shape[0], 0))
            w_hi = np.clip((z - self._lo[keep]) / self._width[keep], 0.0, 1.0)
            w = _membership_products(w_hi, rule_ends(len(keep)))
        return w[0] if np.ndim(x) == 1 else w

    @property
    def uncertain(self) -> Mapping:
        """The uncertain parameters and their ranges ``{Symbol: (lo, hi)}`` (read-only)."""
        return MappingProxyType(self._uncertain)

    @property
    def ngains(self) -> int:
        """Number of measured rules (``rule_table.shape[0]``): the gains of a controller."""
        return self.rule_table.shape[0]

    @property
    def gain_rules(self) -> np.ndarray:
        """For every rule, its measured rule (the gain it is scheduled with).

        Examples
        --------
        >>> import numpy as np
        >>> ts = TSSystem.from_vertices(np.zeros((4, 1, 1)), np.ones((1, 1)), uncertain=4)
        >>> ts.gain_rules.tolist()
        [0, 0, 0, 0]
        """
        out = np.empty(self.nrules, int)
        for i, row in enumerate(self.rule_table):
            out[row] = i
        return out

    def _user_weights(self, x, s) -> np.ndarray:
        """The user's weights at every point, checked convex."""
        args = self._arguments(x, s)
        n, r = len(self.states), self.nrules // self.polytope
        rows = []
        for point in args:
            w = np.asarray(self._weight_fn(point[:n], point[n:] if self.scheduling else None),
                           dtype=float)
            if not _convex(w, r):
                raise ValueError(
                    f"weights(x, s) must return {r} non-negative weights summing to "
                    f"1; at x={point[:n].tolist()} it returned {np.round(w, 12).tolist()}")
            rows.append(w)
        return np.array(rows).reshape(-1, r)

    def _theta(self, theta: Mapping | None) -> list:
        """The uncertain parameters' values (numbers, or arrays of one per point), in
        order (default: :attr:`params`)."""
        if not self.uncertain:
            return []
        values = {**self.params, **{str(k): v for k, v in dict(theta or {}).items()}}
        unknown = sorted(set(values) - {str(p) for p in self.uncertain} - {'uncertain_weights'})
        if unknown:
            raise ValueError(f"theta: {unknown} are not uncertain parameters of the model "
                             f"({[str(p) for p in self.uncertain]})")
        out = []
        for p in self.uncertain:
            v = np.asarray(values[str(p)], dtype=float)
            if v.ndim > 1 or not np.all(np.isfinite(v)):
                raise ValueError(f"theta: the value of {p} must be a finite number (or one "
                                 f"per point), got {values[str(p)]!r}")
            out.append(v)
        return out

    def _vertex_weights(self, theta: Mapping | None) -> np.ndarray:
        """The polytope's vertex weights (default equal), checked convex."""
        w = dict(theta or {}).get('uncertain_weights', self.params['uncertain_weights'])
        w = np.asarray(w, dtype=float)
        if not _convex(w, self.polytope):
            raise ValueError(f"uncertain_weights must be {self.polytope} non-negative numbers "
                             f"summing to 1, got {np.round(w, 12).tolist()}")
        return w

    def _premises_at(self, point: list[float]) -> np.ndarray:
        """Premise values at one point given as a list of floats."""
        return np.array([p._fun.point(*(point[i] for i in idx))
                         for p, idx in zip(self.premises, self._premise_index, strict=True)])

    def weights_from_premises(self, z) -> np.ndarray:
        """Rule weights of the premises from their values `z` of shape (N, q) (the
        polytope's vertices not included)."""
        z = np.atleast_2d(np.asarray(z, dtype=float))
        if not self.premises:
            return np.ones((z.shape[0], 1))
        if z.shape[0] == 1:                 # one point: Kronecker products in plain floats
            w = [1.0]
            for zi, lo, width in zip(z[0].tolist(), self._lo.tolist(), self._width.tolist(),
                                     strict=True):
                wh = min(max((zi - lo) / width, 0.0), 1.0)
                w = [a * b for a in w for b in (1.0 - wh, wh)]
            return np.array([w])
        w_hi = np.clip((z - self._lo) / self._width, 0.0, 1.0)
        return _membership_products(w_hi, self._ends)

    def blended(self, x, s=None, theta: Mapping | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Blended matrices ``(sum_k w_k A_k, sum_k w_k B_k)`` at `x`, `s` (and `theta`)."""
        w = self.weights(x, s, theta)
        return np.tensordot(w, self.A, axes=1), np.tensordot(w, self.B, axes=1)

    def check_exact(self, samples: int = 1000, seed: int = 0) -> ExactnessCheck:
        """Largest error of the blended TS matrices against the symbolic model.

        Draws `samples` uniform random points of the validity domain (states
        without bounds do not enter ``A``, ``B`` and are set to 0) and
        returns ``max |sum_k w_k A_k - A(x, s)|`` and the same for B.

        Examples
        --------
        >>> import sympy as sp
        >>> x = sp.Symbol('x')
        >>> sys = tssys(sp.Matrix([[-2 - x**2]]), sp.Matrix([[1]]), [x], ['u'],
        ...             {x: (-1, 1)})
        >>> sys.check_exact(samples=200).A < 1e-12
        True

        """
        if self._model is None:
            raise ValueError("this TSSystem was built from vertices and has no symbolic model "
                             "to check against")
        rng = np.random.default_rng(seed)
        args = self.states + self.scheduling + tuple(self.uncertain)
        pts = np.zeros((samples, len(args)))
        for j, sym in enumerate(args):
            if sym in self._domain:
                lo, hi = self._domain[sym]
                pts[:, j] = rng.uniform(lo, hi, samples)
            elif sym in self.scheduling:
                raise ValueError(f"scheduling symbol {sym} has no bounds in the domain")
        n, ns = len(self.states), len(self.scheduling)
        theta = {str(p): pts[:, n + ns + i] for i, p in enumerate(self.uncertain)}
        Ats, Bts = self.blended(pts[:, :n], pts[:, n:n + ns] if ns else None, theta)
        errs = []
        for mat, ts in zip(self._model, (Ats, Bts), strict=True):
            exact = evaluate_matrix(mat, args, pts)
            errs.append(float(np.max(np.abs(ts - exact))) if exact.size else 0.0)
        return ExactnessCheck(errs[0], errs[1], samples)

    def augment_integrators(self, outputs, name: str | None = None) -> TSSystem:
        """The model with integrators of chosen outputs, for integral action.

        New states ``xi' = C x`` (``xi[k+1] = xi[k] + C x[k]`` in discrete
        time) are appended: ``A_k -> [[A_k, 0], [C, 0]]`` (or ``[[A_k, 0],
        [C, I]]``), ``B_k -> [[B_k], [0]]``, the premises unchanged.  A PDC
        design that stabilises the augmented model drives the integrated
        outputs to rest, so constant disturbances entering with the input
        leave no steady-state error in ``C x`` (the states of the
        integrators are part of the feedback: ``u = -F [x; xi]``).

        Parameters
        ----------
        outputs : sequence of str or sympy.Symbol, or array_like (p, n)
            State names to integrate, or the rows of ``C``.
        name : str, optional
            Name of the new system.

        Returns
        -------
        TSSystem
            States ``x`` then ``int_<output>`` (or ``int_y<i>``).

        Examples
        --------
        >>> import sympy as sp
        >>> x1, x2 = sp.symbols('x1 x2')
        >>> A = sp.Matrix([[0, 1], [-1 - x1**2, -1]])
        >>> ts = tssys(A, sp.Matrix([[0], [1]]), [x1, x2], ['u'], {x1: (-1, 1)})
        >>> aug = ts.augment_integrators(['x1'])
        >>> aug.nrules, [str(s) for s in aug.states], aug.A[0][2].tolist()
        (2, ['x1', 'x2', 'int_x1'], [1.0, 0.0, 0.0])

        """
        n = len(self.states)
        names = [str(s) for s in self.states]
        if isinstance(outputs, (list, tuple)) and all(isinstance(o, (str, sp.Symbol))
                                                      for o in outputs):
            unknown = [str(o) for o in outputs if str(o) not in names]
            if unknown or not outputs:
                raise ValueError(f"augment_integrators: {unknown or 'no outputs'} are not "
                                 f"states of the model ({names})")
            C = np.eye(n)[[names.index(str(o)) for o in outputs]]
            labels = [f"int_{o}" for o in outputs]
        else:
            C = np.atleast_2d(np.asarray(outputs, dtype=float))
            if C.ndim != 2 or C.shape[1] != n or not np.all(np.isfinite(C)):
                raise ValueError(f"augment_integrators: C must have shape (p, {n}), got "
                                 f"{np.shape(outputs)}")
            labels = [f"int_y{i}" for i in range(C.shape[0])]
        p, r, m = C.shape[0], self.nrules, self.B.shape[2]
        tail = np.eye(p) if self.dt else np.zeros((p, p))
        A = np.array([np.block([[Ak, np.zeros((n, p))], [C, tail]]) for Ak in self.A])
        B = np.concatenate([self.B, np.zeros((r, p, m))], axis=1)
        weights = None if self._weight_fn is None else \
            (lambda x, s, f=self._weight_fn: f(np.asarray(x)[..., :n], s))
        return TSSystem(A, B, [] if weights else self.premises,
                        list(self.states) + [sp.Symbol(lab) for lab in labels], self.inputs,
                        self.scheduling, name=name or f"{self.name}_integral",
                        overlap=self.overlap, domain=self._domain, weights=weights, dt=self.dt,
                        uncertain=self.uncertain, polytope=self.polytope)

    def local_models(self) -> list[control.StateSpace]:
        """The r vertex models ``(A_k, B_k, I, 0)`` as :class:`control.StateSpace`."""
        n, m = len(self.states), len(self.inputs)
        names = dict(states=[str(s) for s in self.states],
                     inputs=[str(s) for s in self.inputs],
                     outputs=[str(s) for s in self.states])
        return [control.ss(self.A[k], self.B[k], np.eye(n), np.zeros((n, m)), self.dt,
                           name=f"{self.name}_rule{k}", **names)
                for k in range(self.nrules)]

    def __str__(self) -> str:
        lines = [super().__str__().split("\n\nUpdate")[0],
                 f"Rules: {self.nrules} ({len(self.premises)} premises"
                 f"{', common B' if self.common_B else ''})"]
        lines += [f"  z{i + 1} = {p.expr} in [{p.bounds[0]:.6g}, {p.bounds[1]:.6g}]"
                  + ("" if known else " (unmeasured)")
                  for i, (p, known) in enumerate(zip(self.premises, self.measured, strict=True))]
        if self.uncertain or self.polytope > 1:
            lines.append(f"Gains scheduled on {self.ngains} measured rules"
                         + "".join(f"; {p} in [{lo:.6g}, {hi:.6g}]"
                                   for p, (lo, hi) in self.uncertain.items())
                         + (f"; polytope of {self.polytope} vertices" if self.polytope > 1
                            else ""))
        return "\n".join(lines)

    def __repr__(self) -> str:
        prem = ", ".join(f"{p.name} in [{p.bounds[0]:.4g}, {p.bounds[1]:.4g}]"
                         for p in self.premises)
        return (f"<TSSystem {self.name}: {self.nrules} rules, premises [{prem}]; "
                f"{list(self.input_labels)} -> {list(self.output_labels)}>")

    @property
    def domain(self) -> Mapping | None:
        """The validity box ``{symbol: (lo, hi)}`` (read-only), or None without one.

        Examples
        --------
        >>> import sympy as sp, tsfuzzy
        >>> x = sp.Symbol('x')
        >>> ts = tsfuzzy.tssys(sp.Matrix([[sp.cos(x)]]), sp.Matrix([[1]]), [x], ['u'],
        ...                    {x: (-1, 1)})
        >>> dict(ts.domain)
        {x: (-1.0, 1.0)}
        """
        return None if self._domain is None else MappingProxyType(self._domain)

    @property
    def user_weights(self) -> bool:
        """True if the memberships are a callable of the user's (``weights=``), not
        products of sector memberships of premises."""
        return self._weight_fn is not None

    def state_bounds(self, box: Mapping | None = None) -> list[tuple[int, str, float, float]]:
        """``(index, name, lo, hi)`` of the states bounded in `box` (default: the domain).

        Parameters
        ----------
        box : dict, optional
            ``{state name: (lo, hi)}``; default the model's domain.

        Returns
        -------
        list of (int, str, float, float)

        Examples
        --------
        >>> import sympy as sp, tsfuzzy
        >>> x, y = sp.symbols('x y')
        >>> ts = tsfuzzy.tssys(sp.Matrix([[sp.cos(x), 0], [0, -1]]), sp.Matrix([[1], [0]]),
        ...                    [x, y], ['u'], {x: (-1, 2)})
        >>> ts.state_bounds()
        [(0, 'x', -1.0, 2.0)]
        """
        if box is None:
            if self._domain is None:
                raise ValueError("this model has no domain; give box={state: (lo, hi)}")
            box = {str(k): v for k, v in self._domain.items()}
        return [(i, str(sym), *box[str(sym)]) for i, sym in enumerate(self.states)
                if str(sym) in box]

    # --- private ------------------------------------------------------

    def _point(self, x, s) -> list[float]:
        """One point (states then scheduling signals) as a list of floats, checked."""
        point = np.asarray(x, dtype=float).tolist()
        if s is not None:
            point += np.asarray(s, dtype=float).tolist()
        if len(point) != len(self.states) + len(self.scheduling) or \
                (self.scheduling and s is None):
            self._arguments(np.atleast_2d(x), None if s is None else np.atleast_2d(s))
        return point

    def _arguments(self, x, s) -> np.ndarray:
        """States then scheduling signals as rows (N, n + ns), shapes checked.

        Points are rows (N, n); python-control's layout (n, N), as in
        ``resp.states``, is recognised when only its first axis has n entries.
        """
        x = _points(x, len(self.states))
        n, ns = len(self.states), len(self.scheduling)
        if x.shape[1] != n:
            raise ValueError(f"x must have {n} entries per point {[str(v) for v in self.states]}"
                             f", got shape {x.shape}: give points as rows (N, {n}) or as "
                             f"python-control's columns ({n}, N)")
        if ns == 0:
            return x
        if s is None:
            raise ValueError(f"scheduling signals {[str(v) for v in self.scheduling]} "
                             "are required (argument s)")
        s = _points(s, ns)
        if s.shape[1] != ns:
            raise ValueError(f"s must have {ns} entries per point, got shape {s.shape}")
        s = np.broadcast_to(s, (x.shape[0], ns)) if s.shape[0] == 1 else s
        if s.shape[0] != x.shape[0]:
            raise ValueError(f"x has {x.shape[0]} points but s has {s.shape[0]}")
        return np.hstack([x, s])

    def _ts_update(self, t, x, u, params):
        m = len(self.inputs)
        theta = None if not params else \
            {k: v for k, v in params.items() if k in self.params}
        A, B = self.blended(x, u[m:] if len(self.scheduling) else None, theta)
        return A @ x + B @ u[:m]

    def _ts_output(self, t, x, u, params):
        return x


def tssys(A: sp.Matrix | None = None, B: sp.Matrix | None = None, states=(), inputs=(),
          domain: Mapping | None = None, premises: Sequence | None = None, scheduling=(),
          name: str | None = None, *, f=None, dt: float = 0,
          uncertain: Mapping | None = None) -> TSSystem:
    """Create a TS system from a symbolic model (:meth:`TSSystem.from_sympy`), or with
    ``f=`` from a vector field (:meth:`TSSystem.from_vector_field`).

    Parameters
    ----------
    A, B : sympy.Matrix, optional
        ``xdot = A(x, s) x + B(x, s) u`` (see :meth:`TSSystem.from_sympy`).
    states, inputs : sequence of sympy.Symbol
    domain : dict
        Validity box ``{symbol: (lo, hi)}``.
    premises, scheduling, name, dt
        As for :meth:`TSSystem.from_sympy` (``dt > 0``: a discrete-time model).
    f : sympy.Matrix or sequence, optional
        A vector field ``xdot = f(x, s, u)`` instead of ``A, B`` (see
        :meth:`TSSystem.from_vector_field`); with ``dt > 0`` it is the
        next-state map ``x[k+1] = f(x[k], s, u[k])``.
    uncertain : dict, optional
        ``{parameter: (lo, hi)}``: parameters known only by their range (the
        premises of them are unmeasured; see :meth:`TSSystem.from_sympy`).

    Returns
    -------
    TSSystem

    Examples
    --------
    >>> import sympy as sp
    >>> x1, x2, s = sp.symbols('x1 x2 s')
    >>> A = sp.Matrix([[0, 1], [-1 - x1**2, s]])
    >>> sys = tssys(A, sp.Matrix([[0], [1]]), [x1, x2], ['u'], {x1: (-1, 1), s: (-1, 0)},
    ...             scheduling=[s])
    >>> sys.nrules, sys.ninputs
    (4, 2)
    >>> u = sp.Symbol('u')
    >>> tssys(f=[x2, -sp.sin(x1) + u], states=[x1, x2], inputs=[u],
    ...       domain={x1: (-1, 1)}).premises[0].name
    'sin(x1)/x1'

    """
    if domain is None:
        raise ValueError("tssys needs a domain: {symbol: (lo, hi)}")
    if f is not None:
        if A is not None or B is not None:
            raise ValueError("give either f= (a vector field) or A and B, not both")
        return TSSystem.from_vector_field(f, states, inputs, domain, scheduling=scheduling,
                                          premises=premises, name=name, dt=dt,
                                          uncertain=uncertain)
    if A is None or B is None:
        raise ValueError("tssys needs A and B, or a vector field f=")
    return TSSystem.from_sympy(A, B, states, inputs, domain, premises=premises,
                               scheduling=scheduling, name=name, dt=dt, uncertain=uncertain)


#
# Private helpers
#

def _membership_products(w_hi: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Rule weights (N, 2**q) from the upper memberships (N, q) of q premises: the
    product over premises of the membership of the end each rule takes."""
    M = np.stack([1.0 - w_hi, w_hi], axis=-1)            # (N, q, 2)
    return np.prod(M[:, np.arange(w_hi.shape[1])[None, :], ends], axis=-1)


def _convex(w: np.ndarray, r: int) -> bool:
    """True if `w` holds r finite, non-negative weights summing to one (to rounding)."""
    return bool(w.shape == (r,) and np.all(np.isfinite(w)) and not np.any(w < -1e-12)
                and abs(w.sum() - 1.0) <= 1e-9)


def _uncertain_ranges(uncertain: Mapping | None) -> dict:
    """``{Symbol: (lo, hi)}`` of the uncertain parameters, checked."""
    if uncertain is None:
        return {}
    if not isinstance(uncertain, Mapping):
        raise TypeError(f"uncertain must be a dict {{parameter: (lo, hi)}}, got {uncertain!r}")
    out = {}
    for key, rng in uncertain.items():
        sym = as_symbols([key], "uncertain")[0]
        try:
            lo, hi = (float(v) for v in rng)
        except (TypeError, ValueError):
            raise ValueError(f"uncertain parameter {sym}: give its range as (lo, hi), "
                             f"got {rng!r}") from None
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise ValueError(f"uncertain parameter {sym}: the range must be finite with "
                             f"lo < hi, got ({lo}, {hi})")
        out[sym] = (lo, hi)
    return out


def _with_ranges(domain: Mapping, ranges: Mapping) -> dict:
    """The domain with the uncertain parameters' ranges, a conflicting bound refused."""
    out = dict(domain)
    for sym, rng in ranges.items():
        given = out.get(sym, out.get(str(sym)))
        if given is not None and tuple(map(float, given)) != rng:
            raise ValueError(f"{sym} is bounded by both domain ({given}) and uncertain ({rng})"
                             "; give its range once, in uncertain=")
        out.pop(str(sym), None)
        out[sym] = rng
    return out


def _polytope_size(polytope) -> int:
    if isinstance(polytope, bool) or not isinstance(polytope, (int, np.integer)) or \
            polytope < 1:
        raise ValueError(f"the polytope's vertex count must be a positive int, got "
                         f"{polytope!r}")
    return int(polytope)


def _rule_table(measured: tuple, nbase: int, polytope: int, user: bool) -> np.ndarray:
    """``table[i, v]``: the rule of measured rule ``i`` at unmeasured vertex ``v``.

    Rule ``k = b polytope + p`` is premise rule ``b`` (bit ``q - 1 - j`` for premise
    ``j``; the user's rule ``b`` with ``weights=``) at polytope vertex ``p``."""
    q = len(measured)
    b = np.arange(nbase)[:, None]
    bits = (b >> (q - 1 - np.arange(q))[None, :]) & 1 if q else np.zeros((nbase, 0), int)
    keep = np.array(measured, bool)

    def index(cols):
        return (cols * (1 << np.arange(cols.shape[1])[::-1])).sum(axis=1) if cols.shape[1] \
            else np.zeros(nbase, int)
    meas = np.arange(nbase) if user else index(bits[:, keep])
    unmeas = np.zeros(nbase, int) if user else index(bits[:, ~keep])
    nmeas = nbase if user else 2 ** int(keep.sum())
    nunm = 1 if user else 2 ** int((~keep).sum())
    table = np.empty((nmeas, nunm * polytope), int)
    for p in range(polytope):
        table[meas, unmeas * polytope + p] = np.arange(nbase) * polytope + p
    return table


def _sampling_period(dt) -> float:
    """0 (continuous time) or a positive finite sampling period."""
    if isinstance(dt, bool) or dt is None:
        raise ValueError(f"dt must be 0 (continuous time) or the sampling period in "
                         f"seconds, got {dt!r}: the discrete criteria need its value")
    try:
        dt = float(dt)
    except (TypeError, ValueError):
        raise ValueError(f"dt must be a number, got {dt!r}") from None
    if not np.isfinite(dt) or dt < 0:
        raise ValueError(f"dt must be 0 or a positive finite number, got {dt}")
    return dt


def _points(x, n: int) -> np.ndarray:
    """Points as rows (N, n), accepting python-control's (n, N) layout."""
    x = np.atleast_2d(np.asarray(x, dtype=float))
    return x.T if x.ndim == 2 and x.shape[1] != n and x.shape[0] == n else x
