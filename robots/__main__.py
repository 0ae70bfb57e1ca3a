"""``python -m robots`` is the ``stancelab`` command."""

import sys

from .cli import main

sys.exit(main())
