"""``python -m mbs`` is the ``mbs`` command."""

import sys

from .app.cli import main

sys.exit(main())
