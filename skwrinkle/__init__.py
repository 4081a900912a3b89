"""skwrinkle: global/local analysis of partly wrinkled thin membranes on scikit-fem.

Data flows one way: a global wrinkling-membrane model (:mod:`skwrinkle.membrane`) finds the
taut, wrinkled and slack regions; local shell models (:mod:`skwrinkle.shell`) of the
wrinkled regions, driven by the global boundary displacements, resolve the wrinkles.
Units: mm, N, MPa throughout.
"""
__version__ = "0.2.0"
