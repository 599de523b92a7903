"""python -m oleostrut.studies: the same as ``oleostrut report`` (cli.py)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
