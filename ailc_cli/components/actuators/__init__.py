"""The book's actuators, each a module under the contract of its form — the same contract an
actuator of one's own implements — named by its YAML (``module:
ailc_cli.components.actuators.backlash``):

- :mod:`.dead_zone`: the dead zone (2.3), form (2.3) (chapter 2's controller compensates it;
  a black box to the others);
- :mod:`.backlash`: the backlash-like hysteresis (4.3), form u = A(v, t, z);
- :mod:`.none`: u = v, form u = v;
- :mod:`.saturation`: the saturation (5.3), form (5.3) (chapter 5's controller compensates it).

The forms' contract is in :mod:`ailc_cli.components.actuator`.
"""
