"""The ``nwn`` command line: one module per command group, assembled in :mod:`nwn.cli.main`."""

from .main import build_parser, main

__all__ = ["build_parser", "main"]
