"""``python -m trackdecay ...``: the command line, as the ``trackdecay`` script runs it."""

import sys

from trackdecay.cli import main

if __name__ == "__main__":
    sys.exit(main())
