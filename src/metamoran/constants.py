"""Physical constants used across Metamoran, each with its unit in its name."""

SPEED_OF_LIGHT_M_PER_S = 299_792_458.0
"""Speed of light in vacuum (exact, SI definition of the metre)."""

BOLTZMANN_J_PER_K = 1.380_649e-23
"""Boltzmann constant (exact, 2019 SI redefinition)."""

REFERENCE_TEMPERATURE_K = 290.0
"""Standard noise temperature T0 used with noise figures (IEEE Std 100)."""
