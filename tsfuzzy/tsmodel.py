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

from .premise import Premise, as_domain, as_expression, numeric_function

__all__ = ['TSSystem', 'tssys', 'ExactnessCheck', 'rule_ends', 'MAX_PREMISES']

#: Largest number of sector premises (2**16 = 65536 rules): beyond it the vertex
#: matrices alone take gigabytes and the LMIs are out of reach of any solver.
MAX_PREMISES = 16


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


def rule_ends(nprem: int) -> np.ndarray:
    """Which end of each premise every rule takes.

    Parameters
    ----------
    nprem : int
        Number of premises ``q``.

    Returns
    -------
    ndarray of int, shape (2**q, q)
        ``ends[k, i]`` is 1 if rule `k` takes the upper bound of premise `i`
        and 0 if it takes the lower bound.

    Examples
    --------
    >>> rule_ends(2).tolist()
    [[0, 0], [0, 1], [1, 0], [1, 1]]

    """
    k = np.arange(2 ** nprem)[:, None]
    return (k >> (nprem - 1 - np.arange(nprem))[None, :]) & 1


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

    Notes
    -----
    The I/O system has inputs ``inputs + scheduling`` and outputs equal to
    the states.  Outside the validity box the memberships are saturated (see
    :class:`Premise`), so the dynamics are defined everywhere but exact only
    inside it.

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
                 domain: Mapping | None = None, weights=None, dt: float = 0) -> None:
        self.states = _symbols(states, "states")
        dt = _sampling_period(dt)
        self.inputs = _symbols(inputs, "inputs")
        self.scheduling = _symbols(scheduling, "scheduling")
        n, m, q = len(self.states), len(self.inputs), len(premises)
        if weights is not None and not callable(weights):
            raise TypeError(f"weights must be a callable weights(x, s), got {weights!r}")
        if weights is not None and premises:
            raise ValueError("give either premises (sector memberships) or weights=, not both")
        self._weight_fn = weights
        _check_rule_count(q, n, m)
        r = np.shape(A)[0] if weights is not None and np.ndim(A) == 3 else 2 ** q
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
        known = set(self.states) | set(self.scheduling)
        args = self.states + self.scheduling
        self._premise_index = []
        for z in premises:
            if not isinstance(z, Premise):
                raise TypeError(f"premises must be Premise objects, got {type(z)}")
            if z.bounds is None:
                raise ValueError(f"premise {z.name} has no bounds")
            extra = [str(s) for s in z.symbols if s not in known]
            if extra:
                raise ValueError(f"premise {z.name} uses {extra}, which are neither states "
                                 "nor scheduling symbols")
            self._premise_index.append([args.index(s) for s in z.symbols])
        self.premises = list(premises)
        self._ends = rule_ends(q)
        bounds = np.array([p.bounds for p in self.premises]).reshape(q, 2)
        self._lo, self._width = bounds[:, 0], bounds[:, 1] - bounds[:, 0]
        self._rows = np.arange(q)[None, :]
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
        super().__init__(
            self._ts_update, self._ts_output, name=name, states=state_names,
            inputs=[str(s) for s in self.inputs + self.scheduling], outputs=state_names,
            dt=dt)

    # --- construction -------------------------------------------------

    @classmethod
    def from_sympy(cls, A: sp.Matrix, B: sp.Matrix, states, inputs, domain: Mapping,
                   premises: Sequence | None = None, scheduling=(),
                   name: str | None = None, dt: float = 0) -> TSSystem:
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

        Returns
        -------
        TSSystem

        Raises
        ------
        ValueError
            On wrong shapes, symbols that are neither states nor scheduling
            symbols or missing from the domain, unbounded premises, or an
            entry that is not affine in the given premises.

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
        A = _sympy_matrix(A, "A")
        B = _sympy_matrix(B, "B")
        states = _symbols(states, "states")
        inputs = _symbols(inputs, "inputs")
        scheduling = _symbols(scheduling, "scheduling")
        n, m = len(states), len(inputs)
        if A.shape != (n, n):
            raise ValueError(f"A must be {n} x {n} for {n} states, got {A.shape[0]} x "
                             f"{A.shape[1]}")
        if B.shape != (n, m):
            raise ValueError(f"B must be {n} x {m} for {n} states and {m} inputs, got "
                             f"{B.shape[0]} x {B.shape[1]}")
        clash = set(states) & set(scheduling)
        if clash:
            raise ValueError(f"symbols {sorted(map(str, clash))} are both states and "
                             "scheduling symbols")
        clash = set(inputs) & (set(states) | set(scheduling))
        if clash:
            raise ValueError(f"symbols {sorted(map(str, clash))} are inputs and also states or "
                             "scheduling symbols: a premise may not depend on the control "
                             "input")
        AB = A.row_join(B)
        known = set(states) | set(scheduling)
        for (i, j), entry in np.ndenumerate(np.array(AB, dtype=object)):
            entry = sp.sympify(entry)
            where = f"{_entry_name(i, j, n)} = {entry}"
            if entry.has(sp.I):
                raise ValueError(f"{where} is complex: TS models need real matrices")
            used_inputs = sorted(str(s) for s in entry.free_symbols & set(inputs))
            if used_inputs:
                raise ValueError(
                    f"{where} depends on the input(s) {used_inputs}: premises may not depend "
                    "on the control input (the PDC law would depend on its own output); "
                    "write the model affine in the inputs with B independent of them, or "
                    "make the input a state (add an integrator)")
            extra = sorted(str(s) for s in entry.free_symbols - known)
            if extra:
                raise ValueError(
                    f"{where} uses {extra}, which are neither states nor scheduling "
                    "symbols; substitute their values or declare them in scheduling= "
                    "(signals measured at run time, not the control input)")
        used = sorted(AB.free_symbols, key=str)
        box = as_domain(domain, used, what="the model")
        if premises is None:
            exprs, const, coef = _detect_premises(AB)
        else:
            exprs = [z.expr if isinstance(z, Premise) else as_expression(z, "premise")
                     for z in premises]
            const, coef = _fit_affine(AB, exprs, box, n)
        _check_rule_count(len(exprs), n, m)
        given = {i: z for i, z in enumerate(premises or []) if isinstance(z, Premise)}
        prem = [given[i].bounded(box) if i in given else Premise(e).bounded(box)
                for i, e in enumerate(exprs)]
        ends = rule_ends(len(prem))
        values = np.array([[z.bounds[e] for z, e in zip(prem, row, strict=True)]
                           for row in ends]).reshape(len(ends), len(prem))
        vertices = const[None] + np.einsum('ki,iab->kab', values, coef)
        return cls(vertices[:, :, :n], vertices[:, :, n:], prem, states, inputs,
                   scheduling, name=name, model=(A, B), domain=box, dt=dt)

    @classmethod
    def from_vector_field(cls, f, states, inputs, domain: Mapping, scheduling=(),
                          premises: Sequence | None = None,
                          name: str | None = None, dt: float = 0) -> TSSystem:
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
            Sampling period (0: continuous time), as for :meth:`from_sympy`.

        Returns
        -------
        TSSystem

        Raises
        ------
        ValueError
            If `f` is not affine in the inputs (naming the entry), has an
            offset at the origin (naming it, with the shift to an
            equilibrium to make), or cannot be factored.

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
        states = _symbols(states, "states")
        inputs = _symbols(inputs, "inputs")
        scheduling = _symbols(scheduling, "scheduling")
        f = _sympy_matrix(f, "f")
        if f.shape[0] == 1 and f.shape[1] != 1:
            f = f.T
        n = len(states)
        if f.shape != (n, 1):
            raise ValueError(f"f must have {n} entries (one per state), got shape {f.shape}")
        for i, fi in enumerate(f):
            if sp.sympify(fi).has(sp.I):
                raise ValueError(f"f[{i}] = {fi} is complex: TS models need real dynamics")
        B = f.jacobian(list(inputs)) if inputs else sp.zeros(n, 0)
        for (i, j), entry in np.ndenumerate(np.array(B, dtype=object)):
            used = sorted(str(s) for s in sp.sympify(entry).free_symbols & set(inputs))
            if used:
                raise ValueError(
                    f"f is not affine in the inputs: df[{i}]/d{inputs[j]} = {entry} depends "
                    f"on {used}; TS/PDC design needs xdot = A(x) x + B(x) u (make the input a "
                    "state with an integrator if it enters nonlinearly)")
        drift = f.subs({u: 0 for u in inputs})
        offset = [sp.simplify(d.subs({x: 0 for x in states})) for d in drift]
        bad = [(i, o) for i, o in enumerate(offset) if o != 0]
        if bad:
            where = "; ".join(f"f[{i}](0, 0) = {o}" for i, o in bad)
            raise ValueError(
                f"the origin is not an equilibrium: {where}. Shift to an equilibrium "
                "(x_e, u_e) with f(x_e, u_e) = 0: write f in x~ = x - x_e, u~ = u - u_e")
        A = _factor_drift(drift, states, B)
        ts = cls.from_sympy(A, B, states, inputs, domain, premises=premises,
                            scheduling=scheduling, name=name, dt=dt)
        return ts

    @property
    def factorization(self) -> tuple[sp.Matrix, sp.Matrix] | None:
        """The symbolic ``(A(x, s), B(x, s))`` of the model (None if built from vertices)."""
        return self._model

    @classmethod
    def from_vertices(cls, A, B, premises: Sequence[Premise] = (), states=None, inputs=None,
                      scheduling=(), name: str | None = None, overlap=None,
                      weights=None, dt: float = 0) -> TSSystem:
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

        """
        A = np.asarray(A, dtype=float)
        B = np.asarray(B, dtype=float)
        if A.ndim != 3:
            raise ValueError(f"A must have shape (r, n, n), got {A.shape}")
        n = A.shape[1]
        m = B.shape[-1] if B.ndim >= 2 else 0
        states = [f"x{i}" for i in range(n)] if states is None else states
        inputs = [f"u{i}" for i in range(m)] if inputs is None else inputs
        return cls(A, B, premises, states, inputs, scheduling, name=name, overlap=overlap,
                   weights=weights, dt=dt)

    # --- evaluation ---------------------------------------------------

    def premise_values(self, x, s=None) -> np.ndarray:
        """Premise values ``z`` at states `x` and scheduling signals `s`.

        Parameters
        ----------
        x : array_like, shape (n,), (N, n) or (n, N)
            States: one point, points as rows, or python-control's layout
            (``resp.states``, points as columns), recognised when only its
            first axis has n entries (with N = n, rows are points).
        s : array_like, shape (ns,), (N, ns) or (ns, N), optional
            Scheduling signals (required if the system has any), same rule.

        Returns
        -------
        ndarray, shape (q,) or (N, q)

        """
        if np.ndim(x) == 1 and (s is None or np.ndim(s) == 1):
            return self._premises_at(self._point(x, s))
        args = self._arguments(x, s)
        z = np.column_stack([p(*args[:, idx].T) for p, idx in
                             zip(self.premises, self._premise_index, strict=True)]) \
            if self.premises else np.zeros((args.shape[0], 0))
        return z

    def weights(self, x, s=None) -> np.ndarray:
        """Rule weights ``w_k`` (non-negative, summing to one).

        Parameters
        ----------
        x : array_like, shape (n,), (N, n) or (n, N)
            States (see :meth:`premise_values` for the orientation rule).
        s : array_like, shape (ns,), (N, ns) or (ns, N), optional
            Scheduling signals (required if the system has any).

        Returns
        -------
        ndarray, shape (r,) or (N, r)
            Products of the premise memberships, in rule order.

        """
        if self._weight_fn is not None:
            w = self._user_weights(x, s)
        else:
            w = self.weights_from_premises(np.atleast_2d(self.premise_values(x, s)))
        return w[0] if np.ndim(x) == 1 else w

    def _user_weights(self, x, s) -> np.ndarray:
        """The user's weights at every point, checked convex."""
        args = self._arguments(x, s)
        n = len(self.states)
        rows = []
        for point in args:
            w = np.asarray(self._weight_fn(point[:n], point[n:] if self.scheduling else None),
                           dtype=float)
            if w.shape != (self.nrules,) or not np.all(np.isfinite(w)) or \
                    np.any(w < -1e-12) or abs(w.sum() - 1.0) > 1e-9:
                raise ValueError(
                    f"weights(x, s) must return {self.nrules} non-negative weights summing to "
                    f"1; at x={point[:n].tolist()} it returned {np.round(w, 12).tolist()}")
            rows.append(w)
        return np.array(rows).reshape(-1, self.nrules)

    def _premises_at(self, point: list[float]) -> np.ndarray:
        """Premise values at one point given as a list of floats."""
        return np.array([p._fun.point(*(point[i] for i in idx))
                         for p, idx in zip(self.premises, self._premise_index, strict=True)])

    def weights_from_premises(self, z) -> np.ndarray:
        """Rule weights from premise values `z` of shape (N, q)."""
        z = np.atleast_2d(np.asarray(z, dtype=float))
        if not self.premises:
            return np.ones((z.shape[0], 1))
        w_hi = np.clip((z - self._lo) / self._width, 0.0, 1.0)
        if z.shape[0] == 1:                                  # one point: Kronecker products
            w = [1.0]
            for wh in w_hi[0].tolist():
                w = [a * b for a in w for b in (1.0 - wh, wh)]
            return np.array([w])
        M = np.stack([1.0 - w_hi, w_hi], axis=-1)            # (N, q, 2)
        return np.prod(M[:, self._rows, self._ends], axis=-1)

    def blended(self, x, s=None) -> tuple[np.ndarray, np.ndarray]:
        """Blended matrices ``(sum_k w_k A_k, sum_k w_k B_k)`` at `x`, `s`."""
        w = self.weights(x, s)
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
        args = self.states + self.scheduling
        pts = np.zeros((samples, len(args)))
        for j, sym in enumerate(args):
            if sym in self._domain:
                lo, hi = self._domain[sym]
                pts[:, j] = rng.uniform(lo, hi, samples)
            elif sym in self.scheduling:
                raise ValueError(f"scheduling symbol {sym} has no bounds in the domain")
        n = len(self.states)
        Ats, Bts = self.blended(pts[:, :n], pts[:, n:])
        errs = []
        for mat, ts in zip(self._model, (Ats, Bts), strict=True):
            exact = _evaluate_matrix(mat, args, pts)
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
                        overlap=self.overlap, domain=self._domain, weights=weights, dt=self.dt)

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
                  for i, p in enumerate(self.premises)]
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
        A, B = self.blended(x, u[m:])
        return A @ x + B @ u[:m]

    def _ts_output(self, t, x, u, params):
        return x


def tssys(A: sp.Matrix | None = None, B: sp.Matrix | None = None, states=(), inputs=(),
          domain: Mapping | None = None, premises: Sequence | None = None, scheduling=(),
          name: str | None = None, *, f=None, dt: float = 0) -> TSSystem:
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
        A vector field ``xdot = f(x, s, u)`` instead of ``A, B``.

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
                                          premises=premises, name=name, dt=dt)
    if A is None or B is None:
        raise ValueError("tssys needs A and B, or a vector field f=")
    return TSSystem.from_sympy(A, B, states, inputs, domain, premises=premises,
                               scheduling=scheduling, name=name, dt=dt)


#
# Private helpers
#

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


def _symbols(seq, what: str) -> tuple[sp.Symbol, ...]:
    if isinstance(seq, (str, sp.Symbol)):
        seq = [seq]
    out = []
    for s in seq:
        sym = sp.Symbol(s) if isinstance(s, str) else s
        if not isinstance(sym, sp.Symbol):
            raise TypeError(f"{what} must be sympy Symbols or names, got {s!r}")
        out.append(sym)
    if len(set(out)) != len(out):
        raise ValueError(f"{what} contain duplicates: {[str(s) for s in out]}")
    return tuple(out)


def _sympy_matrix(M, what: str) -> sp.Matrix:
    if not isinstance(M, sp.MatrixBase):
        raw = np.array(M, dtype=object)
        bad = [repr(e) for e in raw.ravel() if isinstance(e, str)]
        if bad:
            raise ValueError(f"{what} has string entries {bad[:3]}: write the entries as "
                             "sympy expressions (strings are never evaluated)")
    try:
        M = sp.Matrix(M)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{what} must be a sympy Matrix (or nested list): {err}") from None
    return M


def _points(x, n: int) -> np.ndarray:
    """Points as rows (N, n), accepting python-control's (n, N) layout."""
    x = np.atleast_2d(np.asarray(x, dtype=float))
    return x.T if x.ndim == 2 and x.shape[1] != n and x.shape[0] == n else x


def _check_rule_count(q: int, n: int, m: int) -> None:
    """Refuse more than MAX_PREMISES premises up front, with what it would take."""
    if q > MAX_PREMISES:
        r = 2.0 ** q
        gib = r * n * (n + m) * 8 / 2 ** 30
        raise ValueError(
            f"{q} premises give 2**{q} = {r:.3g} rules, above the limit of 2**{MAX_PREMISES}: "
            f"the vertex matrices alone would take {gib:.3g} GiB and the LMIs {r:.3g} blocks "
            "(pairwise: r^2/2). Use fewer premises (merge entries that share a "
            "nonlinearity, factor the vector field differently, or freeze slow ones as "
            "scheduling signals)")


def _entry_name(i: int, j: int, n: int) -> str:
    return f"A[{i},{j}]" if j < n else f"B[{i},{j - n}]"


def _split(entry: sp.Expr) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """entry = const + coef * core, core with a canonical sign and unit factor."""
    const, rest = sp.sympify(entry).as_coeff_Add()
    coef, core = sp.factor_terms(rest).as_coeff_Mul()
    if core.could_extract_minus_sign():
        coef, core = -coef, -core
    return const, coef, core


def _detect_premises(AB: sp.Matrix):
    """One premise per distinct non-constant entry (up to factor and offset)."""
    nrow, ncol = AB.shape
    const = np.zeros((nrow, ncol))
    cores: list[sp.Expr] = []
    terms = []
    for i in range(nrow):
        for j in range(ncol):
            entry = sp.sympify(AB[i, j])
            if not entry.free_symbols:
                const[i, j] = float(entry)
                continue
            c0, c, core = _split(entry)
            const[i, j] = float(c0)
            idx = next((k for k, e in enumerate(cores) if _same(e, core)), None)
            if idx is None:
                cores.append(core)
                idx = len(cores) - 1
            terms.append((idx, i, j, float(c)))
    coef = np.zeros((len(cores), nrow, ncol))
    for idx, i, j, c in terms:
        coef[idx, i, j] = c
    return cores, const, coef


def _same(a: sp.Expr, b: sp.Expr) -> bool:
    if a.free_symbols != b.free_symbols:
        return False
    diff = sp.expand(a - b)
    return diff == 0 or sp.simplify(diff) == 0


def _fit_affine(AB: sp.Matrix, exprs, box, n: int, nsamples: int = 64, seed: int = 1):
    """Write every entry as const + sum_i c_i z_i by least squares, checked."""
    syms = sorted(set().union(AB.free_symbols, *(e.free_symbols for e in exprs)), key=str)
    missing = [str(s) for s in syms if s not in box]
    if missing:
        raise ValueError(f"symbols {missing} used in the premises are missing from the domain")
    rng = np.random.default_rng(seed)
    pts = np.column_stack([rng.uniform(*box[s], nsamples) for s in syms]) \
        if syms else np.zeros((nsamples, 0))
    cols = [np.ones(nsamples)]
    for e in exprs:
        values = numeric_function(e, syms)(*pts.T)
        if not np.all(np.isfinite(values)):
            raise ValueError(f"premise {e} is not finite on the domain")
        cols.append(values)
    basis = np.column_stack(cols)
    nrow, ncol = AB.shape
    const = np.zeros((nrow, ncol))
    coef = np.zeros((len(exprs), nrow, ncol))
    for i in range(nrow):
        for j in range(ncol):
            entry = sp.sympify(AB[i, j])
            target = numeric_function(entry, syms)(*pts.T)
            sol, *_ = np.linalg.lstsq(basis, target, rcond=None)
            resid = np.max(np.abs(basis @ sol - target))
            if resid > 1e-9 * max(1.0, np.max(np.abs(target))):
                raise ValueError(
                    f"{_entry_name(i, j, n)} = {entry} is not an affine function of the "
                    f"given premises {[str(e) for e in exprs]} (residual {resid:.3g}); add a "
                    "premise for it")
            sol[np.abs(sol) < 1e-12 * max(1.0, np.max(np.abs(sol)))] = 0.0
            const[i, j] = sol[0]
            coef[:, i, j] = sol[1:]
    return const, coef


def _factor_drift(drift: sp.Matrix, states, B: sp.Matrix) -> sp.Matrix:
    """``A(x)`` with ``A(x) x = drift``, with the fewest distinct premises in ``[A B]``."""
    n = len(states)
    fixed = sp.zeros(n, n)
    choices = []                        # (row, [(column, coefficient), ...]) per term
    for i in range(n):
        rest = sp.Integer(0)
        for term in sp.Add.make_args(sp.expand(drift[i])):
            opts = [(j, sp.cancel(term / x)) for j, x in enumerate(states)
                    if sp.simplify(term.subs(x, 0)) == 0]
            if not opts:
                rest += term
            elif len(opts) == 1 or any(not c.free_symbols for _, c in opts):
                j, c = next(((j, c) for j, c in opts if not c.free_symbols), opts[0])
                fixed[i, j] += c
            else:
                choices.append((i, opts))
        for j, c in _split_along_states(rest, states):
            fixed[i, j] += c
    pick = _greedy_choice(choices)
    best = _assemble(fixed, choices, pick)
    best_cost = _premise_cost(best, B)
    improved = True
    while improved:                    # local search: change one term's state at a time
        improved = False
        for t, (_, opts) in enumerate(choices):
            for k in range(len(opts)):
                if k == pick[t]:
                    continue
                trial = pick[:t] + [k] + pick[t + 1:]
                A = _assemble(fixed, choices, trial)
                cost = _premise_cost(A, B)
                if cost < best_cost:
                    pick, best, best_cost, improved = trial, A, cost, True
    return best


def _split_along_states(rest: sp.Expr, states) -> list[tuple[int, sp.Expr]]:
    """``R(x) = sum_j [R(x_1..x_j, 0..) - R(x_1..x_j-1, 0..)]``, each bracket over x_j."""
    if rest == 0:
        return []
    zero = {x: 0 for x in states}
    out, prev = [], rest.subs(zero)
    for j, x in enumerate(states):
        zero.pop(x)
        cur = rest.subs(zero)
        diff = sp.simplify(cur - prev)
        if diff != 0:
            out.append((j, sp.cancel(diff / x)))
        prev = cur
    return out


def _greedy_choice(choices) -> list[int]:
    """For every term, the state whose coefficient's core the most terms can share."""
    counts: dict[str, int] = {}
    for _, opts in choices:
        for key in {str(_split(c)[2]) for _, c in opts}:
            counts[key] = counts.get(key, 0) + 1
    return [max(range(len(opts)), key=lambda k, o=opts: (
        counts[str(_split(o[k][1])[2])], -len(o[k][1].free_symbols))) for _, opts in choices]


def _assemble(fixed: sp.Matrix, choices, pick) -> sp.Matrix:
    A = fixed.copy()
    for (i, opts), k in zip(choices, pick, strict=True):
        j, c = opts[k]
        A[i, j] += c
    return A.applyfunc(sp.cancel)


def _premise_cost(A: sp.Matrix, B: sp.Matrix) -> tuple[int, int]:
    """(distinct premises of [A B], symbols in them): what the factorization minimises."""
    cores, _, _ = _detect_premises(A.row_join(B))
    return len(cores), sum(len(c.free_symbols) for c in cores)


def _evaluate_matrix(M: sp.Matrix, args, pts: np.ndarray) -> np.ndarray:
    """Evaluate a symbolic matrix at N points: array (N, rows, cols)."""
    out = np.zeros((pts.shape[0],) + M.shape)
    for (i, j), entry in np.ndenumerate(np.array(M, dtype=object)):
        out[:, i, j] = numeric_function(sp.sympify(entry), args)(*pts.T)
    return out
