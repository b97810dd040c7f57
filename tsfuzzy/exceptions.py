# exceptions.py - exceptions raised by tsfuzzy
"""Exceptions of tsfuzzy."""

__all__ = ['InfeasibleError', 'CertificateError']


class InfeasibleError(ValueError):
    """The LMIs of a synthesis problem have no solution, proven by a checked certificate.

    Raised only when a dual infeasibility certificate was re-checked with
    numpy (never on the solver's word alone).  The message names the
    criteria and the relaxation, and says what would work where that was
    cheap to find.

    Attributes
    ----------
    certificate : tsfuzzy.conic.InfeasibilityCertificate or None
        The verified dual certificate.
    hints : list of str
        What would work (largest feasible decay rate, ...).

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

    def __init__(self, message: str, certificate=None, hints=()) -> None:
        super().__init__(message)
        self.certificate = certificate
        self.hints = list(hints)

    def add_hints(self, hints) -> None:
        """Append computed hints to the message."""
        self.hints += list(hints)
        if hints:
            self.args = (self.args[0] + " Found: " + "; ".join(hints) + ".",)


class CertificateError(RuntimeError):
    """No point passed the independent numeric re-check, though the LMIs may be feasible.

    No controller is returned in that case; the message gives the best
    margin reached, or says that feasibility could not be decided.

    Examples
    --------
    >>> issubclass(CertificateError, RuntimeError)
    True
    """
