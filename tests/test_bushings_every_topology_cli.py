"""The commands on every bushable topology's bushed example (issue 21 s. 2, issue 20 s. 2).

``kc`` (the compliant K&C: a bushed file's sweeps are quasi-static equilibria),
``compliance`` and ``equilibrium`` on each described topology with bushable mounts
(:attr:`Topology.bushing_mounts`), in this process.  The physics is tested by properties
in ``tests/test_bushings_every_topology.py``; here each command's JSON object.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_bushings_every_topology import KINDS, _file


@pytest.mark.parametrize("kind", KINDS)
def test_commands_on_the_bushed_example(cli_json, kind):
    """``kc`` (compliant: bushed), ``compliance`` and ``equilibrium`` of each bushed example.

    Each exits 0 with one JSON object without NaN (``cli_json``); kc's travel sweep has its
    points and its camber is finite; compliance says it is bushed; the equilibrium's pad
    force (the tyre's) is positive.  Warnings (a C++ build being unloadable) may be on stderr.
    """
    path = str(_file(kind))
    obj = cli_json("kc", path, "--steps", "3", "--travel", "-0.03", "0.03", notes=True)
    camber = obj["travel_sweep"]["camber"]
    assert len(camber) == 3 and np.all(np.isfinite(camber))
    obj = cli_json("compliance", path, "--points", "3", "--load", "fy", notes=True)
    assert obj["bushed"] is True
    obj = cli_json("equilibrium", path, notes=True)
    assert obj["tyre_force"] > 0.0, obj["tyre_force"]
