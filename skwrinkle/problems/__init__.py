"""Membrane problems by description, each with its mesh, loads and supports:
:mod:`~skwrinkle.problems.description` (a mesh with named boundaries and points, the
material, loads and supports by name) and its global analysis
:mod:`~skwrinkle.problems.description_model`, which returns the
:mod:`~skwrinkle.problems.global_model` that the rest of the procedure
(:mod:`skwrinkle.globallocal`) reads; :mod:`~skwrinkle.problems.corner`, the paper's
corner-loaded square with its own global model builder, and its description
:mod:`~skwrinkle.problems.corner_description`; the twisted-hub annulus
:mod:`~skwrinkle.problems.twisted_hub` and the sheared rectangle
:mod:`~skwrinkle.problems.sheared_rectangle` as descriptions; and
:mod:`~skwrinkle.problems.annulus`, the Lamé annulus with its closed-form wrinkled zone."""

__all__: list = []      # the problems are in the modules, not re-exported here
