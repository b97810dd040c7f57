# _doc.py - shared pieces of docstrings
"""Private helper: text shared by several docstrings, written once."""

from collections.abc import Callable

_HEADER = "    Examples\n    --------\n"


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
