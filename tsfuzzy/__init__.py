# __init__.py - tsfuzzy: Takagi-Sugeno fuzzy model-based control
"""tsfuzzy: Takagi-Sugeno fuzzy model-based control in the style of python-control.

The pipeline, one module each:

* :mod:`tsfuzzy.premise` -- bounded premises, sector memberships, automatic bounds;
* :mod:`tsfuzzy.tsmodel` -- exact TS models from sympy (:class:`TSSystem`);
* :mod:`tsfuzzy.lmi` -- affine matrix expressions and LMI problems;
* :mod:`tsfuzzy.conic` -- conic form: equilibration, margins, infeasibility proofs;
* :mod:`tsfuzzy.backend_clarabel`, :mod:`tsfuzzy.backend_cvxpy` -- solver back ends;
* :mod:`tsfuzzy.ipm` -- a structured primal-dual interior-point method (experimental);
* :mod:`tsfuzzy.criteria` -- design criteria contributing LMI blocks;
* :mod:`tsfuzzy.relaxations` -- from pair blocks to constraints;
* :mod:`tsfuzzy.synthesis` -- :func:`pdc`, certified synthesis;
* :mod:`tsfuzzy.controller` -- PDC controllers as python-control systems;
* :mod:`tsfuzzy.observer` -- fuzzy observers and observer-based output feedback;
* :mod:`tsfuzzy.simulation` -- stiffness-aware piecewise simulation;
* :mod:`tsfuzzy.analysis` -- certified region, feasibility envelope, validity monitor;
* :mod:`tsfuzzy.plotting` -- one function per figure;
* :mod:`tsfuzzy.exceptions` -- :class:`InfeasibleError`, :class:`CertificateError`.

"""

from . import analysis as _analysis
from . import backend_clarabel as _backend_clarabel
from . import backend_cvxpy as _backend_cvxpy
from . import conic as _conic
from . import controller as _controller
from . import criteria as _criteria
from . import exceptions as _exceptions
from . import ipm as _ipm
from . import lmi as _lmi
from . import observer as _observer
from . import plotting as _plotting
from . import premise as _premise
from . import relaxations as _relaxations
from . import simulation as _simulation
from . import synthesis as _synthesis
from . import tsmodel as _tsmodel
from .analysis import *  # noqa: F401,F403
from .backend_clarabel import *  # noqa: F401,F403
from .backend_cvxpy import *  # noqa: F401,F403
from .conic import *  # noqa: F401,F403
from .controller import *  # noqa: F401,F403
from .criteria import *  # noqa: F401,F403
from .exceptions import *  # noqa: F401,F403
from .ipm import *  # noqa: F401,F403
from .lmi import *  # noqa: F401,F403
from .observer import *  # noqa: F401,F403
from .plotting import *  # noqa: F401,F403
from .premise import *  # noqa: F401,F403
from .relaxations import *  # noqa: F401,F403
from .simulation import *  # noqa: F401,F403
from .synthesis import *  # noqa: F401,F403
from .tsmodel import *  # noqa: F401,F403

__version__ = "0.1.0"
_MODULES = (_premise, _tsmodel, _lmi, _conic, _backend_clarabel, _backend_cvxpy, _ipm,
            _criteria, _relaxations, _synthesis, _controller, _observer, _simulation, _analysis,
            _plotting, _exceptions)
__all__ = [name for mod in _MODULES for name in mod.__all__]
