"""``python -m nwn`` runs the command line."""

import sys

from nwn.cli import main

__all__: list[str] = []

sys.exit(main())
