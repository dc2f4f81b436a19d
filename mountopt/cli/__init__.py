"""The ``mountopt`` command line: one module per command group, no physics here."""

from .app import app

__all__ = ["app"]
