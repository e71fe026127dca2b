#!/usr/bin/env python3
"""Build every FMU under fmu_src/ into dist/ (see abs_cosim.build.builder for what it does).

    python build_fmu.py [--dest DIR] [--force] [MODEL ...]
"""

import sys

from abs_cosim.build.builder import main

if __name__ == "__main__":
    sys.exit(main())
