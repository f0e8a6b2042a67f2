"""``python -m pipsym.derive`` = ``pipsym derive``."""

import sys

from pipsym.cli import main

raise SystemExit(main(["derive", *sys.argv[1:]]))
