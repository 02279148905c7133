"""Applications on top of the core and both node packages.

The layers, each importing only the ones below it (checked by ``tests/test_layers.py``):

1. core, ``rotorcm`` without ``rotorcm.apps``: errors, validation, parameter specs, signals,
   bearings, messages, bags, importers, ROS helpers;
2. ``rotor_sim_node`` and ``fault_analyzer_node``: the simulator and the analyzer, which
   never import each other;
3. ``rotorcm.apps``: the command line (``cli``), reports (``report``), studies (``study``),
   sweeps, the demo and the kernel warm-up, the only modules that use both node packages.
"""
