# _doc.py - shared pieces of docstrings
"""Private helper: text shared by several docstrings, written once."""

from collections.abc import Callable

_HEADER = "    Examples\n    --------\n"

#: Opening lines shared by many Examples sections: Tanaka & Wang's two-rule model.
TWO_RULE_EXAMPLE = """    >>> import numpy as np, tsfuzzy
    >>> z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    >>> A = np.array([[[2.0, -10], [1, 0]], [[-1.0, -10], [1, 0]]])
    >>> ts = tsfuzzy.TSSystem.from_vertices(A, np.array([[1.0], [0]]), [z])
"""

#: Opening lines of Examples sections on the pendulum, sin(x1)/x1 in |x1| <= 1.
PENDULUM_EXAMPLE = """    >>> import numpy as np, sympy as sp, control, tsfuzzy
    >>> x1, x2 = sp.symbols('x1 x2')
    >>> A = sp.Matrix([[0, 1], [9.81 * sp.sin(x1) / x1, -0.5]])
    >>> ts = tsfuzzy.tssys(A, sp.Matrix([[0], [1]]), [x1, x2], ['u'], {x1: (-1, 1)})
"""


def insert_at_examples(text: str, before: bool = True) -> Callable:
    """Decorator inserting `text` before the Examples section, or at its start.

    Examples
    --------
    >>> @insert_at_examples("    Returns\\n    -------\\n    int\\n\\n")
    ... def f():
    ...     '''Answer.
    ...
    ...     Examples
    ...     --------
    ...     >>> f()
    ...     42
    ...     '''
    ...     return 42
    >>> "Returns" in f.__doc__
    True

    """
    def decorate(fn: Callable) -> Callable:
        if _HEADER not in (fn.__doc__ or ""):
            raise ValueError(f"{fn.__name__} has no Examples section")
        new = text + _HEADER if before else _HEADER + text
        fn.__doc__ = fn.__doc__.replace(_HEADER, new, 1)
        return fn

    return decorate
