"""python -m abs_cosim: the abs-cosim command line."""

import sys

from .apps.cli import main

sys.exit(main())
