"""The AUV Dubins mission of Kladis et al. (2025), stage by stage.

Runs the default mission of :mod:`auv_example.mission` (the same as
``python -m auv_example``) and writes its ten figures and ``summary.json``.
"""

import json
import os
import sys

import matplotlib

matplotlib.use("Agg")

from auv_example.mission import load_config, run_mission, write_outputs  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("TSFUZZY_EXAMPLES_OUT", ".")
result = run_mission(load_config())
summary = write_outputs(result, out)
print(json.dumps({k: summary[k] for k in ('lmi', 'tracking', 'validity', 'cost')},
                 indent=1, default=float)[:3000])
