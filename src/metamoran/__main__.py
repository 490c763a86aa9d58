"""``python -m metamoran`` is the ``metamoran`` command."""

import sys

from .cli.main import main

sys.exit(main())
