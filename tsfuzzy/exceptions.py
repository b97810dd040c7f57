# exceptions.py - exceptions raised by tsfuzzy
"""Exceptions of tsfuzzy."""

__all__ = ['InfeasibleError', 'CertificateError']


class InfeasibleError(ValueError):
    """The LMIs of a synthesis problem have no solution (as the solver reports).

    The message names the criteria, the relaxation and the solver status,
    and suggests what to try next.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    >>> A = np.array([[[1.0, 0], [0, -1]]] * 2)          # unstable mode, not actuated
    >>> ts = tsfuzzy.TSSystem.from_vertices(A, np.array([[0.0], [1]]), [z])
    >>> try:
    ...     tsfuzzy.pdc(ts)
    ... except InfeasibleError as err:
    ...     print(str(err)[:40])
    the LMIs are infeasible: criteria Stabil
    """


class CertificateError(RuntimeError):
    """The solver's answer failed the independent numeric re-check, or the solver failed.

    No controller is returned in that case; the message names the worst LMI.

    Examples
    --------
    >>> issubclass(CertificateError, RuntimeError)
    True
    """
