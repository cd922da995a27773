"""``python -m aeroflex.cli``: the same as ``aeroflex``."""

import sys

from . import main

sys.exit(main())
