"""The book's components, each a module under one contract a user's module also implements:
plants, actuator nonlinearities, learning laws, observers, RBF networks, Nussbaum functions,
the boundary layer, chapter 6's manipulator and the observer LMI; :mod:`.extension` loads a
module of one's own. Imports only :mod:`ailc_cli.engine`.
"""
