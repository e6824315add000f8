"""The defaults of :func:`mbs.simulate`, in a module of their own that imports nothing, so
that the command line states them in its help without loading the engine."""

#: The integration methods of :func:`mbs.simulate`: the engine's numba integrators, then
#: ``scipy.integrate.solve_ivp``'s.
METHODS = ("dopri5", "dop853", "rk4", "genalpha", "RK45", "DOP853", "LSODA", "Radau", "BDF")
#: The default of ``simulate(max_samples=...)``: the most output samples a run may allocate.
MAX_SAMPLES = 10_000_000
#: The default relative and absolute tolerances of the adaptive methods: engineering accuracy
#: (the rotor_column run-up's Ω(20 s) within 1e-4 rad/s of a tight reference with dopri5).
RTOL = 1e-6
ATOL = 1e-8
