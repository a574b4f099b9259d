"""``python -m orchestrator`` runs the ``mcosim`` command line."""
import sys

from .cli import main

sys.exit(main())
