# generation.py - constraint generation over the vertices of unmeasured premises
"""Constraint generation: a design solved on the few of its vertex conditions that bind.

A model with premises the controller cannot measure has its conditions at every
vertex of those premises (:func:`tsfuzzy.relax_rules`): for the robust AUV error
model, 64 vertices of 32 measured rules, 2048 blocks, of which a few hundred bind.
The design is solved on the conditions of two opposite vertices (every unmeasured
premise at its lower end, then at its upper end); every condition of the design is
re-checked with numpy at the point (:func:`tsfuzzy.certify`); the most violated
ones (as many as the measured rules, at least 4) are added and the design solved
again, until the point passes the whole certificate, which is then the
controller's.  Each round's problem has a subset of the design's constraints, so
its optimum bounds the design's and a proof that it is infeasible is a proof for
the design (the dual certificate, with zero multipliers on the conditions left
out): a refusal often comes in the first rounds.  A round that is undecided, or a
selection that grows past :data:`GENERATION_FULL_SHARE` of the conditions, hands
over to the whole design.

This is the cutting-plane (constraint generation) scheme of semi-infinite
programming (Reemtsen & Rückmann (eds.), *Semi-Infinite Programming*, Kluwer
1998), here on a finite set, so it ends in at most as many rounds as there are
conditions.

"""

from __future__ import annotations

import time
from collections.abc import Callable

from .certificate import certify
from .exceptions import CertificateError, InfeasibleError
from .pipeline import Design
from .relaxations import VertexSelection, rule_table, vertex_key, vertex_of

__all__ = ['generation_applies', 'generate', 'solve_vertices', 'GENERATION_MIN_RULES',
           'GENERATION_MIN_VERTICES', 'GENERATION_FULL_SHARE', 'VERTEX_MODES']

#: ``vertices="auto"`` generates the conditions of models with at least this many rules...
#: (``benchmarks/generation.py``: on the 2048-rule robust AUV model generation measured 1.1-1.2x
#: faster for designs that exist and 6-14x for refusals; on random polytopes of 256-1024
#: rules with 4 states it measured 0.46-0.91x when the design exists: each round re-checks
#: every condition, which costs about as much as solving small blocks)
GENERATION_MIN_RULES = 1024

#: ... and at least this many vertices of the unmeasured premises.
GENERATION_MIN_VERTICES = 8

#: Past this share of the vertex conditions selected, the whole design is solved.
GENERATION_FULL_SHARE = 0.5

#: The values of ``vertices`` in :func:`tsfuzzy.pdc` and :func:`tsfuzzy.is_feasible`.
VERTEX_MODES = ('auto', 'all', 'generated')


def generation_applies(ts, vertices: str = 'auto') -> bool:
    """Whether a design of `ts` is solved by constraint generation.

    Parameters
    ----------
    ts : TSSystem
    vertices : {"auto", "all", "generated"}
        ``"all"``: every vertex condition in one problem; ``"generated"``: constraint
        generation; ``"auto"``: generation for models of at least
        :data:`GENERATION_MIN_RULES` rules and :data:`GENERATION_MIN_VERTICES`
        vertices of unmeasured premises, where it measured faster
        (``benchmarks/generation.py``).

    Returns
    -------
    bool

    Raises
    ------
    ValueError
        For another `vertices`, or ``"generated"`` on a model whose premises are all
        measured (it has no vertex conditions to generate).

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(-np.ones((4, 1, 1)), np.ones((1, 1)), uncertain=4)
    >>> generation_applies(ts), generation_applies(ts, 'generated')
    (False, True)
    """
    if vertices not in VERTEX_MODES:
        raise ValueError(f"vertices must be one of {VERTEX_MODES}, got {vertices!r}")
    nvertices = rule_table(ts).shape[1]
    if vertices == 'generated' and nvertices == 1:
        raise ValueError("vertices='generated': the model has no unmeasured premises (every "
                         "condition is at its one vertex); use vertices='all'")
    if vertices == 'auto':
        return nvertices >= GENERATION_MIN_VERTICES and ts.nrules >= GENERATION_MIN_RULES
    return vertices == 'generated'


def generate(ts, criteria, relaxation: str, relax: Callable, formulation: str, family,
             attempt: Callable) -> tuple:
    """Solve a design by constraint generation over its vertex conditions.

    Parameters
    ----------
    ts, criteria : the design's model and criteria.
    relaxation : str
        The relaxation's name.
    relax : callable
        The relaxation.
    formulation : str
    family : LyapunovFamily
    attempt : callable
        ``attempt(design)``: a tuple whose first item is a :class:`~tsfuzzy.pipeline.Point`
        of the design (certified on its own constraints), or raises
        :class:`~tsfuzzy.InfeasibleError` / :class:`~tsfuzzy.CertificateError`.

    Returns
    -------
    (result, design, rounds)
        `attempt`'s result on the last round, whose point's certificate is replaced by
        the whole design's (passed), and that round's design; or ``(None, None,
        rounds)`` when the whole design is to be solved (a round undecided, or the
        selection past :data:`GENERATION_FULL_SHARE`).  `rounds` has one dict per round:
        ``constraints`` (the round's LMIs), ``violated`` (vertex conditions failed at its
        point; None for a round proven infeasible), ``time`` [s] and ``whole`` (False:
        the caller marks its own solve of the whole design True).

    Raises
    ------
    InfeasibleError
        When a round's conditions are proven infeasible; its message says on how many
        of the design's vertex conditions.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> from tsfuzzy.pipeline import synthesise
    >>> ts = tsfuzzy.TSSystem.from_vertices(
    ...     np.array([[[0.0, 1], [a, -1]] for a in np.linspace(-2, 2, 8)]),
    ...     np.array([[0.0], [1]]), uncertain=8)
    >>> crit = (tsfuzzy.DecayRate(0.2),)
    >>> result, design, rounds = generate(ts, crit, 'single', tsfuzzy.single, 'general',
    ...                                   tsfuzzy.quadratic,
    ...                                   lambda d: synthesise(d, 'clarabel', {}))
    >>> result[0].certificate.passed, rounds[-1]['violated']
    (True, 0)
    """
    nvertices = rule_table(ts).shape[1]
    selection = VertexSelection(relax, frozenset({0, nvertices - 1}))
    rounds: list[dict] = []
    while True:
        t0 = time.perf_counter()
        design = Design.build(ts, criteria, relaxation, selection, formulation,
                              lyapunov=family)
        try:
            result = attempt(design)
        except InfeasibleError as err:
            rounds.append(dict(constraints=len(design.prob.sizes), violated=None,
                               time=time.perf_counter() - t0, whole=False))
            raise InfeasibleError(
                f"{err} [proven on {_count(design)} conditions at {len(selection.vertices)} "
                f"of the {nvertices} vertices of the unmeasured premises (constraint "
                "generation): the other conditions only add constraints]",
                certificate=err.certificate, hints=err.hints) from err
        except CertificateError:
            return None, None, rounds
        P, gains, _, extra = result[0].user()
        whole = certify(ts, criteria, relax, P, gains, extra, design.fold, family,
                        design.law)
        violated = sorted((c for c in whole.checks if not c.passed), key=lambda c: c.margin)
        rounds.append(dict(constraints=len(design.prob.sizes), violated=len(violated),
                           time=time.perf_counter() - t0, whole=False))
        if not violated:
            result[0].certificate = whole
            return result, design, rounds
        new = [vertex_key(c.name) for c in violated]
        if None in new:                 # a condition of the round itself: not generated
            return None, None, rounds
        selection = VertexSelection(relax, selection.whole,
                                    selection.names | set(new[:max(ts.ngains, 4)]))
        total = [k for c in whole.checks if (k := vertex_key(c.name)) is not None]
        if sum(selection.keeps(vertex_of(k), k) for k in total) > \
                GENERATION_FULL_SHARE * len(total):
            return None, None, rounds


def solve_vertices(ts, criteria, relaxation: str, relax: Callable, formulation: str, family,
                   attempt: Callable, vertices: str = 'auto') -> tuple:
    """A design by constraint generation where `vertices` asks for it
    (:func:`generation_applies`), else, or when generation hands over, the whole design.

    Parameters
    ----------
    ts, criteria, relaxation, relax, formulation, family, attempt
        As for :func:`generate`.
    vertices : {"auto", "all", "generated"}

    Returns
    -------
    (result, design, rounds)
        `attempt`'s result and the design it solved; `rounds` as for :func:`generate`,
        the solve of the whole design (if any) last with ``whole`` True, or None without
        generation.

    Raises
    ------
    InfeasibleError, CertificateError
        As `attempt` (or a round of :func:`generate`) raises them.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> from tsfuzzy.pipeline import synthesise
    >>> ts = tsfuzzy.TSSystem.from_vertices(-np.ones((2, 1, 1)), np.ones((1, 1)), uncertain=2)
    >>> result, design, rounds = solve_vertices(
    ...     ts, (tsfuzzy.DecayRate(0.2),), 'single', tsfuzzy.single, 'general',
    ...     tsfuzzy.quadratic, lambda d: synthesise(d, 'clarabel', {}))
    >>> result[0].certificate.passed, rounds
    (True, None)
    """
    rounds = None
    if generation_applies(ts, vertices):
        found, design, rounds = generate(ts, criteria, relaxation, relax, formulation, family,
                                         attempt)
        if found is not None:
            return found, design, rounds
    t0 = time.perf_counter()
    design = Design.build(ts, criteria, relaxation, relax, formulation, lyapunov=family)
    found = attempt(design)
    if rounds is not None:
        rounds.append(dict(constraints=len(design.prob.sizes), violated=0,
                           time=time.perf_counter() - t0, whole=True))
    return found, design, rounds


def _count(design: Design) -> int:
    """The vertex conditions of a design's problem."""
    return sum(vertex_key(name) is not None for name, _, _ in design.lmi.constraints)
