"""``python -m powderbreak`` is the ``powderbreak`` command."""

import sys

from .cli import main

sys.exit(main())
