"""AUV trajectory tracking with tsfuzzy (Kladis, Doitsidis & Tsourveloudis, 2025).

Built only on the public tsfuzzy API:

* :mod:`auv_example.vehicle` -- the underactuated AUV of Eq. (1), parameters and limits;
* :mod:`auv_example.dubins` -- shortest Dubins paths (six words) and multi-leg plans;
* :mod:`auv_example.reference` -- reference states and thrusts along a path (Eqs. 3-7);
* :mod:`auv_example.tracking` -- tracking error, feed-forward, the error dynamics as a
  TS model, and the input-bounded optimal PDC design;
* :mod:`auv_example.actuators` -- the headroom the feed-forward leaves to the feedback;
* :mod:`auv_example.sizing` -- the error box and input bound chosen for the mission;
* :mod:`auv_example.guarantee` -- what a design proves about a whole mission, junctions
  included;
* :mod:`auv_example.closed_loop` -- the simulated vehicle under feed-forward and feedback;
* :mod:`auv_example.evaluation` -- box, saturation, convergence and verdict of a flown
  mission (shared by the mission and the campaign);
* :mod:`auv_example.mission` -- the pipeline (``run_mission``, ``fly``) and
  ``python -m auv_example``;
* :mod:`auv_example.report` -- ``summary.json`` (every key documented) and the files;
* :mod:`auv_example.cli` -- what the command lines share (``--out``, errors, exit codes);
* :mod:`auv_example.executors` -- local processes or a Dask cluster for the campaign;
* :mod:`auv_example.campaign` -- Monte Carlo robustness of one design;
* :mod:`auv_example.figures` -- the ten figures;
* :mod:`auv_example.envelope` -- which error boxes make the LMIs feasible.

``mission.toml`` beside this file documents every key of a mission file (it holds the
embedded defaults).
"""
