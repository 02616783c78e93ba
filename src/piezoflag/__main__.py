"""``python -m piezoflag`` runs the command-line interface."""

import sys

from piezoflag.cli import main

sys.exit(main())
