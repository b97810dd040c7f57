# __init__.py - tsfuzzy: Takagi-Sugeno fuzzy model-based control
"""tsfuzzy: Takagi-Sugeno fuzzy model-based control in the style of python-control.

The pipeline, one module each:

* :mod:`tsfuzzy.premise` -- bounded premises, sector memberships, automatic bounds;
* :mod:`tsfuzzy.sector` -- sympy to vertex matrices (premise detection, drift factoring);
* :mod:`tsfuzzy.tsmodel` -- the TS system at run time (:class:`TSSystem`);
* :mod:`tsfuzzy.lmi` -- affine matrix expressions and LMI problems;
* :mod:`tsfuzzy.conic` -- conic form: equilibration, margins, solver statuses;
* :mod:`tsfuzzy.infeasibility` -- the re-check of a dual proof of infeasibility;
* :mod:`tsfuzzy.solvers` -- the solver contract, its registry and dispatcher;
* :mod:`tsfuzzy.backend_clarabel`, :mod:`tsfuzzy.backend_cvxpy`, :mod:`tsfuzzy.ipm` --
  the back ends (Clarabel, any cvxpy solver, tsfuzzy's structured interior-point method);
* :mod:`tsfuzzy.search` -- bisection and the first candidate that certifies;
* :mod:`tsfuzzy.lyapunov` -- Lyapunov families (their variables and pair-block core);
* :mod:`tsfuzzy.laws` -- control laws (PDC);
* :mod:`tsfuzzy.criteria` -- design criteria contributing LMI blocks;
* :mod:`tsfuzzy.relaxations` -- from pair blocks to constraints;
* :mod:`tsfuzzy.shapes` -- a relaxation that uses the memberships' shapes;
* :mod:`tsfuzzy.conditions` -- the LMIs of one design;
* :mod:`tsfuzzy.certificate` -- the numpy re-check of a design (no solver);
* :mod:`tsfuzzy.coordinates` -- the state coordinates a design is solved in;
* :mod:`tsfuzzy.pipeline` -- the solve strategy of one design (internal);
* :mod:`tsfuzzy.generation` -- constraint generation over the vertices of unmeasured
  premises;
* :mod:`tsfuzzy.diagnostics` -- refusal messages and hints;
* :mod:`tsfuzzy.synthesis` -- :func:`pdc`, :func:`is_feasible`, feasibility searches;
* :mod:`tsfuzzy.stability` -- :func:`is_stable`, stability analysis in the P form;
* :mod:`tsfuzzy.rates` -- membership rates, and the region a Lyapunov function proves;
* :mod:`tsfuzzy.maps` -- feasibility maps over two model parameters;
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
from . import certificate as _certificate
from . import conditions as _conditions
from . import conic as _conic
from . import controller as _controller
from . import coordinates as _coordinates
from . import criteria as _criteria
from . import diagnostics as _diagnostics
from . import exceptions as _exceptions
from . import generation as _generation
from . import infeasibility as _infeasibility
from . import ipm as _ipm
from . import laws as _laws
from . import lmi as _lmi
from . import lyapunov as _lyapunov
from . import maps as _maps
from . import observer as _observer
from . import pipeline as _pipeline
from . import plotting as _plotting
from . import premise as _premise
from . import rates as _rates
from . import relaxations as _relaxations
from . import search as _search
from . import sector as _sector
from . import shapes as _shapes
from . import simulation as _simulation
from . import solvers as _solvers
from . import stability as _stability
from . import synthesis as _synthesis
from . import tsmodel as _tsmodel
from .analysis import *  # noqa: F401,F403
from .backend_clarabel import *  # noqa: F401,F403
from .backend_cvxpy import *  # noqa: F401,F403
from .certificate import *  # noqa: F401,F403
from .conditions import *  # noqa: F401,F403
from .conic import *  # noqa: F401,F403
from .controller import *  # noqa: F401,F403
from .coordinates import *  # noqa: F401,F403
from .criteria import *  # noqa: F401,F403
from .diagnostics import *  # noqa: F401,F403
from .exceptions import *  # noqa: F401,F403
from .generation import *  # noqa: F401,F403
from .infeasibility import *  # noqa: F401,F403
from .ipm import *  # noqa: F401,F403
from .laws import *  # noqa: F401,F403
from .lmi import *  # noqa: F401,F403
from .lyapunov import *  # noqa: F401,F403
from .maps import *  # noqa: F401,F403
from .observer import *  # noqa: F401,F403
from .pipeline import *  # noqa: F401,F403
from .plotting import *  # noqa: F401,F403
from .premise import *  # noqa: F401,F403
from .rates import *  # noqa: F401,F403
from .relaxations import *  # noqa: F401,F403
from .search import *  # noqa: F401,F403
from .sector import *  # noqa: F401,F403
from .shapes import *  # noqa: F401,F403
from .simulation import *  # noqa: F401,F403
from .solvers import *  # noqa: F401,F403
from .stability import *  # noqa: F401,F403
from .synthesis import *  # noqa: F401,F403
from .tsmodel import *  # noqa: F401,F403

__version__ = "0.1.0"
_MODULES = (_premise, _sector, _tsmodel, _lmi, _conic, _infeasibility, _backend_clarabel,
            _backend_cvxpy, _ipm, _solvers, _search, _lyapunov, _laws, _criteria,
            _relaxations, _shapes, _conditions, _certificate, _coordinates, _diagnostics,
            _pipeline, _generation, _controller, _synthesis, _stability, _rates, _maps,
            _observer, _simulation, _analysis, _plotting, _exceptions)
__all__ = [name for mod in _MODULES for name in mod.__all__]
