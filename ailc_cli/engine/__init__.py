"""The numerical core: one iteration of a closed loop on [0, T] under a fixed-step RK4 or an
error-controlled TR-BDF2 loop (:mod:`.loop`), the reference y_d and its derivatives
(:mod:`.reference`), and where numba caches the compiled loops (:mod:`.jitcache`).
Imports nothing else of the package.
"""
