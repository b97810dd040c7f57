# __init__.py - tsfuzzy: Takagi-Sugeno fuzzy model-based control
"""tsfuzzy: Takagi-Sugeno fuzzy model-based control in the style of python-control.

The pipeline, one module each:

* :mod:`tsfuzzy.premise` -- bounded premises, sector memberships, automatic bounds;
* :mod:`tsfuzzy.tsmodel` -- exact TS models from sympy (:class:`TSSystem`);

"""

from .premise import *  # noqa: F401,F403
from .premise import __all__ as _premise_all
from .tsmodel import *  # noqa: F401,F403
from .tsmodel import __all__ as _tsmodel_all

__version__ = "0.1.0"
__all__ = [*_premise_all, *_tsmodel_all]
