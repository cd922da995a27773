"""``python -m aeroflex.studies NAME [options]``: one study, the same as ``aeroflex report --only NAME``."""

import sys

from aeroflex.cli import main

sys.exit(main(["report", "--only", *sys.argv[1:]]))
