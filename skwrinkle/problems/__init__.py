"""Membrane problems by description, each with its mesh, loads and supports:
:mod:`~skwrinkle.problems.corner`, the paper's corner-loaded square (the global model of
the global/local procedure, :mod:`skwrinkle.globallocal`), and
:mod:`~skwrinkle.problems.annulus`, the Lamé annulus with its closed-form wrinkled zone."""

__all__: list = []      # the problems are in the modules, not re-exported here
