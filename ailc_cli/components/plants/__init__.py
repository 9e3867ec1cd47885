"""The book's plants, each a module under the contract of its form — the same contract a plant
of one's own implements — named by its YAML (``module: ailc_cli.components.plants.chapter3``):

- :mod:`.chapter2`: (2.56), form (3.59);
- :mod:`.chapter3`: (3.59) and (4.59) (conf/plant/chapter3.yaml, chapter4.yaml), form (3.59);
- :mod:`.linear`: the linear test plant (not in the book), form (3.59);
- :mod:`.chapter5`: (5.81), form (5.81);
- :mod:`.scalar`: (1.14), form (1.14);
- :mod:`.manipulator`: the two-link arm (6.1), form (6.1).

The forms' contracts are in :mod:`ailc_cli.components.plant` and
:mod:`ailc_cli.components.manipulator`.
"""
