"""`python3 -m dicraster render ...`: the same as the `dicraster` command."""
import sys

from .cli import main

sys.exit(main())
