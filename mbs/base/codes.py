"""Integer codes shared by the model builder, the compiled arrays and the kernels.

The compiled model stores kinds as small integers so that the numba kernels can branch on them;
this module is the one place that says what each integer means.
"""

# Joint types (``ModelArrays.jtype``).
FIXED, REVOLUTE, PRISMATIC, FREE = 0, 1, 2, 3

# Prescribed-motion law kinds (``ModelArrays.presc_kind``); parameters in ``presc_par``.
LAW_CONSTANT = 0   # q = par[0]
LAW_POLYNOMIAL = 1  # q = Σ par[i]·t^i, i < 8
LAW_HARMONIC_PULSE = 2  # q̈ = par[0]·cos(par[1]·(t − par[2]) + par[4]) on [par[2], par[2]+par[3]]
LAW_TABLE = 3  # piecewise-linear q̈ sampled at tab_t, q̇ and q integrated exactly
LAW_USER = 4  # the user motion function
LAW_SPINUP = 5  # smooth spin-up: q̇ = (Ωs/T)(t − T/(2π)·sin(2πt/T)) for t ≤ T, Ωs after

# Status of an evaluation or an integration (``Result.status`` is 0 on success, −1 for a
# scipy failure, one of these otherwise).
OK = 0
SINGULAR_MASS = 1  # the mass matrix of the free coordinates is not positive definite
NON_FINITE = 2  # the state became NaN or infinite
MAX_STEPS = 3  # the step budget was used up
STEP_TOO_SMALL = 4  # the adaptive step fell below the round-off floor
NEWTON_FAILED = 5  # generalized-α: Newton's iteration did not converge
