"""python -m oleostrut: the same as the ``oleostrut`` command (cli.py)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
