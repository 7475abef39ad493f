"""``python -m nwn`` runs the command line."""

import sys

from nwn.cli import main

sys.exit(main())
