"""``python -m mountopt.cli``: the same program as the ``mountopt`` command."""

from .app import app

app()
