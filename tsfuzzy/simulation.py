# simulation.py - fast, stiffness-aware simulation of TS closed loops
"""Simulation of closed loops with stiff dynamics and piecewise-smooth signals.

High-gain PDC designs make closed loops stiff, and reference signals often
jump (at the junctions of a planned path).  :func:`simulate` integrates a
callback ``updfcn(t, x, u, params)`` segment by segment between the given
breakpoints, so that no step straddles a discontinuity, with a
stiffness-switching integrator (LSODA) by default, and returns a
:class:`control.TimeResponseData`.  :func:`simulate_pdc` does this for a TS
model under its PDC controller.

"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import control
import numpy as np
from scipy.integrate import solve_ivp

from ._doc import TWO_RULE_EXAMPLE, insert_at_examples

__all__ = ['simulate', 'simulate_pdc']


def simulate(updfcn: Callable, timepts, x0, inputs: Callable | None = None,
             outfcn: Callable | None = None, params: dict | None = None,
             breakpoints: Sequence[float] = (), method: str = 'LSODA', rtol: float = 1e-8,
             atol: float = 1e-10, states: Sequence[str] | None = None,
             outputs: Sequence[str] | None = None, input_labels: Sequence[str] | None = None,
             sysname: str | None = None, **solve_ivp_kwargs) -> control.TimeResponseData:
    """Integrate ``xdot = updfcn(t, x, u, params)`` piecewise between breakpoints.

    Parameters
    ----------
    updfcn : callable
        ``updfcn(t, x, u, params) -> xdot`` (python-control's convention).
    timepts : array_like
        Increasing output times; the first is the initial time.
    x0 : array_like
        Initial state.
    inputs : callable, optional
        ``inputs(t) -> u`` (default: no input, ``u`` is an empty array).
    outfcn : callable, optional
        ``outfcn(t, x, u, params) -> y`` (default: the state).
    params : dict, optional
        Passed to the callbacks; ``updfcn`` receives a copy with the key
        ``'segment'`` set to the index of the integration segment, so that
        it can evaluate a piecewise signal on the side of a breakpoint that
        the segment is on.
    breakpoints : sequence of float
        Times where the right-hand side may be discontinuous; integration
        restarts there from the state reached (time points on a breakpoint
        belong to the segment that starts there).
    method : str
        :func:`scipy.integrate.solve_ivp` method; LSODA switches between a
        non-stiff and a stiff (BDF) scheme automatically.
    rtol, atol : float
        Tolerances.
    states, outputs, input_labels : sequence of str, optional
        Signal names.
    sysname : str, optional
        Name stored in the response.
    **solve_ivp_kwargs
        Further keywords of :func:`scipy.integrate.solve_ivp`.

    Returns
    -------
    control.TimeResponseData
        With ``states``, ``outputs``, ``inputs``; ``resp.nfev`` holds the
        number of right-hand-side evaluations.

    Examples
    --------
    >>> import numpy as np
    >>> step = lambda t: np.array([1.0 if t >= 1 else 0.0])
    >>> resp = simulate(lambda t, x, u, p: -1e4 * (x - u), np.linspace(0, 2, 5), [0.0],
    ...                 inputs=step, breakpoints=[1.0])
    >>> [round(float(v), 6) + 0.0 for v in resp.states[0]]
    [0.0, 0.0, 0.0, 1.0, 1.0]

    """
    timepts = np.asarray(timepts, dtype=float)
    if timepts.ndim != 1 or timepts.size < 2 or np.any(np.diff(timepts) <= 0):
        raise ValueError("timepts must be an increasing 1-D array with at least two points")
    x = np.asarray(x0, dtype=float).ravel()
    t0, tf = timepts[0], timepts[-1]
    cuts = np.unique(np.concatenate([[t0], [b for b in breakpoints if t0 < b < tf], [tf]]))
    no_input = np.zeros(0)
    u_of = inputs if inputs is not None else (lambda t: no_input)

    if inputs is None:
        def rhs(t, xx, seg_params):
            return np.asarray(updfcn(t, xx, no_input, seg_params), dtype=float).ravel()
    else:
        def rhs(t, xx, seg_params):
            return np.asarray(updfcn(t, xx, inputs(t), seg_params), dtype=float).ravel()

    X = np.empty((x.size, timepts.size))
    nfev, ok, message = 0, True, "success"
    for i, (a, b) in enumerate(zip(cuts[:-1], cuts[1:], strict=True)):
        last = b == tf
        sel = (timepts >= a) & ((timepts <= b) if last else (timepts < b))
        t_eval = np.concatenate([timepts[sel], [] if last else [b]])
        sol = solve_ivp(rhs, (a, b), x, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                        args=(dict(params or {}, segment=i),), **solve_ivp_kwargs)
        nfev += sol.nfev
        if sol.status != 0:
            ok, message = False, f"integration failed at t={sol.t[-1]:.6g}: {sol.message}"
            break
        X[:, np.flatnonzero(sel)] = sol.y[:, :int(sel.sum())]
        x = sol.y[:, -1]
    if not ok:
        raise RuntimeError(message + "; try method='Radau' or looser tolerances")
    U = np.array([np.atleast_1d(u_of(t)) for t in timepts]).T
    Y = X if outfcn is None else np.array(
        [np.atleast_1d(outfcn(t, X[:, i], U[:, i] if U.size else U, params))
         for i, t in enumerate(timepts)]).T
    resp = control.TimeResponseData(
        timepts, Y, X, U if U.size else None, issiso=False, state_labels=states,
        output_labels=outputs if outputs is not None else states,
        input_labels=input_labels, sysname=sysname, success=ok, message=message)
    resp.nfev = nfev
    return resp


@insert_at_examples(TWO_RULE_EXAMPLE, before=False)
def simulate_pdc(ts, ctrl, timepts, x0, scheduling: Callable | None = None,
                 **kwargs) -> control.TimeResponseData:
    """Simulate a TS model under its PDC controller.

    Parameters
    ----------
    ts : TSSystem
        The plant model.
    ctrl : PDCController
        The controller.
    timepts : array_like
        Output times.
    x0 : array_like
        Initial state.
    scheduling : callable, optional
        ``scheduling(t) -> s`` for models with scheduling signals.
    **kwargs
        Passed to :func:`simulate` (``breakpoints``, ``method``, ...).

    Returns
    -------
    control.TimeResponseData
        States, and as outputs the states followed by the controls.

    Examples
    --------
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.5))
    >>> resp = simulate_pdc(ts, ctrl, np.linspace(0, 10, 11), [0.5, 0.5])
    >>> bool(np.abs(resp.states[:, -1]).max() < 1e-2)
    True

    """
    n = len(ts.states)
    sched = (lambda t: np.zeros(0)) if scheduling is None else scheduling

    def update(t, x, u, params):
        s = np.atleast_1d(sched(t)) if len(ts.scheduling) else None
        A, B = ts.blended(x, s)
        return A @ x + B @ ctrl.control(x, s)

    def output(t, x, u, params):
        s = np.atleast_1d(sched(t)) if len(ts.scheduling) else None
        return np.concatenate([x, ctrl.control(x, s)])

    names = [str(s) for s in ts.states]
    x0 = np.asarray(x0, dtype=float).ravel()
    if x0.shape != (n,) or not np.all(np.isfinite(x0)):
        raise ValueError(f"simulate_pdc: x0 must be {n} finite numbers, one per state "
                         f"{[str(v) for v in ts.states]}, got {x0.tolist()}")
    return simulate(update, timepts, x0, outfcn=output,
                    states=names, outputs=names + [str(s) for s in ts.inputs],
                    sysname=f"{ts.name}_closed_loop", **kwargs)
