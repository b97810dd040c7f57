# exceptions.py - exceptions raised by tsfuzzy
"""Exceptions of tsfuzzy."""

__all__ = ['InfeasibleError', 'CertificateError']


class InfeasibleError(ValueError):
    """The LMIs of a synthesis problem have no solution (as the solver reports).

    The message names the criteria, the relaxation and the solver status,
    and suggests what to try next.
    """


class CertificateError(RuntimeError):
    """The solver's answer failed the independent numeric re-check, or the solver failed.

    No controller is returned in that case; the message names the worst LMI.
    """
