# plotting.py - figures of TS models, PDC designs and simulations
"""Plots: one function per figure, each returning a :class:`matplotlib.figure.Figure`.

No function calls ``plt.show()``; save or display the returned figure.

"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ._doc import insert_at_examples

__all__ = ['plot_memberships', 'plot_premises', 'plot_weights', 'plot_eigenvalues',
           'plot_lyapunov']


#: Setup shared by the Examples sections below: a two-rule model, its controller and a
#: simulated closed loop (inserted by the decorator).
_EXAMPLE_SETUP = """    >>> import numpy as np, tsfuzzy
    >>> z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    >>> A = np.array([[[2.0, -10], [1, 0]], [[-1.0, -10], [1, 0]]])
    >>> ts = tsfuzzy.TSSystem.from_vertices(A, np.array([[1.0], [0]]), [z])
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.5))
    >>> resp = tsfuzzy.simulate_pdc(ts, ctrl, np.linspace(0, 5, 51), [0.5, 0.0])
"""


def _grid(n: int, width: float = 10.0, height: float = 2.2):
    ncol = 1 if n <= 3 else 2
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(width, height * nrow + 0.6), squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    return fig, axes.ravel()[:n]


def _premise_labels(ts) -> list[str]:
    """``z1 = <expression>`` (shortened past 45 characters) for every premise."""
    out = []
    for i, p in enumerate(ts.premises):
        text = f"z{i + 1} = {p.expr}"
        out.append(text if len(text) <= 45 else text[:42] + "...")
    return out


def plot_memberships(ts, npoints: int = 201, labels=None) -> Figure:
    """Sector membership functions ``w_lo(z)``, ``w_hi(z)`` of every premise.

    Parameters
    ----------
    ts : TSSystem
    npoints : int
        Points per curve.
    labels : list of str, optional
        Premise labels (default ``z1 = <expression>``).

    Each membership is drawn against the state or scheduling signal its
    premise depends on (over the model's domain) when there is one such
    signal, else against the premise value.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import tsfuzzy
    >>> z = tsfuzzy.Premise('x0', bounds=(-1, 2))
    >>> import numpy as np
    >>> ts = tsfuzzy.TSSystem.from_vertices(-np.ones((2, 1, 1)), np.ones((1, 1)), [z])
    >>> len(plot_memberships(ts).axes)
    1

    """
    labels = labels or _premise_labels(ts)
    fig, axes = _grid(len(ts.premises))
    domain = {str(k): v for k, v in (ts.domain or {}).items()}
    for ax, p, lab in zip(axes, ts.premises, labels, strict=True):
        lo, hi = p.bounds
        sym = str(p.symbols[0]) if len(p.symbols) == 1 else None
        if sym in domain:            # against the signal the premise depends on
            s_grid = np.linspace(*domain[sym], npoints)
            z = np.clip(np.broadcast_to(p(s_grid), s_grid.shape), lo, hi)
            xs, xlabel = s_grid, f"{sym}   ({lab})"
        else:
            z = np.linspace(lo, hi, npoints)
            xs, xlabel = z, lab
        w_lo, w_hi = p.membership(z)
        ax.plot(xs, w_lo, label=f"lower bound {lo:.4g}")
        ax.plot(xs, w_hi, label=f"upper bound {hi:.4g}")
        ax.set_xlabel(xlabel, fontsize=8)
        ax.set_ylabel("membership")
        ax.set_ylim(-0.05, 1.05)
        ax.legend(fontsize=7, loc='center right')
        ax.grid(alpha=0.3)
    fig.suptitle("Sector-nonlinearity membership functions")
    fig.tight_layout()
    return fig


@insert_at_examples(_EXAMPLE_SETUP, before=False)
def plot_premises(ts, timepts, z, labels=None, breakpoints=()) -> Figure:
    """Premise values over time with their bounds.

    Parameters
    ----------
    ts : TSSystem
    timepts : array_like, shape (N,)
    z : array_like, shape (N, q)
        Premise values (:meth:`TSSystem.premise_values`).
    labels : list of str, optional
    breakpoints : sequence of float
        Times to mark (e.g. reference junctions).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = plot_premises(ts, resp.time, ts.premise_values(resp.states.T))
    >>> len(fig.axes)
    1

    """
    z = np.asarray(z)
    labels = labels or _premise_labels(ts)
    fig, axes = _grid(len(ts.premises))
    for i, (ax, p, lab) in enumerate(zip(axes, ts.premises, labels, strict=True)):
        ax.plot(timepts, z[:, i], lw=1.2, label=lab)
        for b in p.bounds:
            ax.axhline(b, color='r', ls='--', lw=0.8)
        for t in breakpoints:
            ax.axvline(t, color='0.8', lw=0.5, zorder=0)
        ax.set_ylabel(lab, fontsize=8)
        ax.grid(alpha=0.3)
    for ax in axes:
        ax.set_xlabel("time [s]")
    fig.suptitle("Premise variables and their bounds (dashed red)"
                 + ("; grey lines: breakpoints" if len(breakpoints) else ""))
    fig.tight_layout()
    return fig


@insert_at_examples(_EXAMPLE_SETUP, before=False)
def plot_weights(timepts, w, max_legend: int = 8) -> Figure:
    """Rule weights ``w_k(t)``: curves and a heat map.

    Parameters
    ----------
    timepts : array_like, shape (N,)
    w : array_like, shape (N, r)
    max_legend : int
        Rules drawn as curves (those with the largest peak weight); the heat
        map shows all of them.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = plot_weights(resp.time, ts.weights(resp.states.T))
    >>> len(fig.axes)                   # curves, heat map, colour bar
    3

    """
    w = np.asarray(w)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    top = np.sort(np.argsort(-w.max(axis=0))[:max_legend])
    for k in top:
        ax1.plot(timepts, w[:, k], lw=0.8, label=f"rule {k}")
    ax1.set_ylabel("weight")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=7, ncol=2, loc='upper right')
    ax1.set_title(f"the {top.size} rules with the largest peak weight" if top.size < w.shape[1]
                  else f"all {w.shape[1]} rules", fontsize=9)
    im = ax2.imshow(w.T, aspect='auto', origin='lower', interpolation='nearest',
                    extent=[timepts[0], timepts[-1], -0.5, w.shape[1] - 0.5], cmap='viridis')
    ax2.set_ylabel("rule k")
    ax2.set_xlabel("time [s]")
    fig.colorbar(im, ax=[ax1, ax2], label="weight")
    fig.suptitle("Normalised rule weights")
    return fig


@insert_at_examples(_EXAMPLE_SETUP, before=False)
def plot_eigenvalues(ctrl) -> Figure:
    """Closed-loop eigenvalues of ``A_k - B_k F_k`` per rule, and eigenvalues of P.

    With unmeasured premises (uncertain parameters) ``F_k`` is the gain of the measured
    rule that rule ``k`` belongs to (:attr:`TSSystem.gain_rules`).

    Parameters
    ----------
    ctrl : PDCController

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> len(plot_eigenvalues(ctrl).axes)        # eigenvalues, colour bar of the rules, P
    3

    """
    ts = ctrl.ts
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    cmap = plt.get_cmap('viridis')
    norm = plt.Normalize(0, max(ts.nrules - 1, 1))
    ev = np.linalg.eigvals(ctrl.vertex_closed_loops())   # (rules, n): one scatter for all
    ax1.scatter(ev.real.ravel(), ev.imag.ravel(), s=12, cmap=cmap, norm=norm,
                c=np.repeat(np.arange(ts.nrules), ev.shape[1]))
    if getattr(ts, 'dt', 0):
        th = np.linspace(0, 2 * np.pi, 200)
        rho = np.exp(-ctrl.alpha * ts.dt)
        ax1.plot(np.cos(th), np.sin(th), 'k-', lw=0.6, label="unit circle")
        ax1.plot(rho * np.cos(th), rho * np.sin(th), 'r--', lw=0.8,
                 label=f"radius exp(-alpha dt) = {rho:.3g}")
        ax1.set_aspect('equal', adjustable='datalim')
    else:
        ax1.axvline(-ctrl.alpha, color='r', ls='--', lw=0.8, label=f"-alpha = {-ctrl.alpha:g}")
    ax1.set_xlabel("Re")
    ax1.set_ylabel("Im")
    ax1.set_title(f"eigenvalues of A_k - B_k F_k, {ts.nrules} rules")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8)
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax1, label="rule k")
    eigP = np.sort(np.linalg.eigvalsh(ctrl.P).ravel())    # every P_k of a fuzzy design
    ax2.bar(np.arange(1, eigP.size + 1), eigP)
    ax2.set_yscale('log')
    ax2.set_xlabel("eigenvalue number (ascending)")
    ax2.set_ylabel("eigenvalue of P")
    ax2.set_title(f"Lyapunov matrix P (condition number {eigP[-1] / eigP[0]:.3g})")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    return fig


@insert_at_examples(_EXAMPLE_SETUP, before=False)
def plot_lyapunov(timepts, V, alpha: float = 0.0, breakpoints=(), label: str = "V = x'Px"
                  ) -> Figure:
    """Lyapunov function ``V(t) = x'Px`` with the decay bound ``V(t0) exp(-2 alpha t)``.

    The bound restarts at every breakpoint (where the state may jump).

    Parameters
    ----------
    timepts : array_like, shape (N,)
    V : array_like, shape (N,)
    alpha : float
        Certified decay rate.
    breakpoints : sequence of float
        Times where the state may jump.
    label : str
        Legend of the curve (``"V = e'Pe"`` for a tracking error, ...).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = plot_lyapunov(resp.time, ctrl.lyapunov(resp.states.T), ctrl.alpha)
    >>> len(fig.axes)
    1

    """
    timepts, V = np.asarray(timepts), np.asarray(V)
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.semilogy(timepts, V, label=label)
    if alpha > 0:
        cuts = [timepts[0], *[b for b in breakpoints if timepts[0] < b < timepts[-1]],
                timepts[-1]]
        for j, (a, b) in enumerate(zip(cuts[:-1], cuts[1:], strict=True)):
            sel = (timepts >= a) & (timepts <= b)
            if sel.any():
                t0 = timepts[sel][0]
                ax.semilogy(timepts[sel], V[sel][0] * np.exp(-2 * alpha * (timepts[sel] - t0)),
                            'r--', lw=0.8, label="decay bound" if j == 0 else None)
    for t in breakpoints:
        ax.axvline(t, color='0.8', lw=0.5, zorder=0)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("V")
    ax.grid(alpha=0.3, which='both')
    ax.legend()
    ax.set_title("Lyapunov function" + (" (grey lines: breakpoints, where the bound restarts)"
                                         if len(breakpoints) else ""))
    fig.tight_layout()
    return fig
