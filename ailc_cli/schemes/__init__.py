"""The controllers: one module per scheme of the book (``chapter2`` … ``chapter6``), chapter
1's classical laws (``classical``) and §1.2.2's scalar laws (``scalar``). An experiment's YAML
names its controller with ``scheme:``; a law's YAML may set another (the classical laws).

**The contract of a scheme module**, which every module here implements (and
``tests/test_schemes.py`` checks of each):

1. ``build(cfg) -> ClosedLoop`` (:class:`ailc_cli.engine.loop.ClosedLoop`): the closed loop
   of a config already checked (:mod:`ailc_cli.config.checks`), assembled by
   :func:`ailc_cli.engine.loop.loop_of`, the one way components join a loop: its ``rhs``,
   ``update`` and ``parts`` (plain functions of its own) call each component's compiled
   function by a global name that ``loop_of`` binds (``plant_accel=plant.accel``). It reads
   only ``cfg``; it has no other side effect than compiling.
2. ``STATES`` and ``SIGNALS``: the names of the state and signal columns its loop always has,
   in order (``build`` may append more, e.g. an adaptive baseline's weights); ``SIG =
   columns(SIGNALS)`` gives the loop the column of each signal by name.
3. The ``rhs`` it compiles holds for any integrator of the engine (RK4 on the grid, TR-BDF2
   between grid points): it reads a delayed state only with ``delayed`` (any t, from the
   history the engine hands it), the previous iteration only with ``at_time`` (any t, from the
   previous traces), y_d and its derivatives only from ``Yd`` (the engine's, at the stage
   time), its functions of t alone (delays, η(t), the components' clocks) only from ``C``,
   which its ``clock`` writes (:mod:`ailc_cli.components.clock`), and noise only from the row
   it is given (held over a step); a value it keeps between steps is a discrete state ``z``,
   advanced by ``update`` at grid points only.
4. ``ACCEPTS``: per component group chosen by name (the law), the package's options its
   loop is written for and a sentence saying what it needs; any other choice is refused before
   a run (``config.checks.check_components``), except a law of one's own, checked by the form
   of its module (rule 5). A group it does not list has nothing to choose.
5. ``PLANT_FORM``, ``ACTUATOR_FORM`` and ``OBSERVER_FORM`` (and ``LAW_FORM`` where its
   learning law along the iterations is a module): the form
   (:class:`ailc_cli.components.form.Form`) that a plant, actuator, observer or law module must
   offer (its ``FORM``, or one that extends it) to be used by it, or a tuple of the forms it
   takes (chapter 2's ``LAW_FORM``: a learning law (3.26) or its baseline's σ-modification).
   Every plant, actuator, observer and law is a module, the book's as one's own
   (:mod:`ailc_cli.components.laws`); without ``LAW_FORM`` it takes only its own laws. A
   branch of the rhs that a component's form decides is chosen by a constant that
   ``loop_of`` binds (``ADAPTIVE=True``): numba compiles only the branch taken, so the other
   branch's component need not exist.
6. ``RULES``: the range of each of its own keys (dotted, from the top of the config), built
   from :mod:`ailc_cli.ranges`; ``LAW_RULES`` (optional): per law, the keys a law ranges its
   own way. A key another controller also declares gets the same rule.
7. ``check(cfg)`` (optional): the checks of its own that tie keys together, raising
   :class:`ailc_cli.errors.ConfigError` naming the key; run after its components were
   accepted, once for the jobs of a sweep that differ only in ``seed`` and ``save*``
   (:data:`ailc_cli.config.jobs.RECORDING`), which it does not read.
8. ``CHOSEN_BY_LAW`` (optional, True): the controller is brought by its law's YAML, so its
   refusals name the law.
"""
