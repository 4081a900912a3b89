"""Meshes of the corner-loaded square membrane (being split into modules: see operations)."""
from .operations import *  # noqa: F401,F403
from .operations import _check_corner, _corner_point  # noqa: F401
