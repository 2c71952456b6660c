"""`python -m garrt_planner.cli`."""

import sys

from garrt_planner.cli import main

sys.exit(main())
