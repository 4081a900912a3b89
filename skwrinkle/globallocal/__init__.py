"""The global/local procedure (being split into one module per step: see local)."""
from .local import *  # noqa: F401,F403
