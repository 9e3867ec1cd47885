"""The book's observers, each a module under the contract of its form — the same contract an
observer of one's own implements — named by its YAML (``module:
ailc_cli.components.observers.state``):

- :mod:`.none`: no observer (chapters 1-4, the state is measured), form "no observer";
- :mod:`.state`: the state observer (5.12) of §5.3, form (5.12);
- :mod:`.error`: the error observer (5.87) of §5.4, form (5.87);
- :mod:`.manipulator`: the manipulator's observer (6.8)/(6.29) of §6.3, form (6.8).

The forms' contract, and the LMIs (5.11) and (6.10) the gains come from, are in
:mod:`ailc_cli.components.observer`.
"""
