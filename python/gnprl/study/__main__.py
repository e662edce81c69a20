"""``python -m gnprl.study``: the benchmark study's command line (:mod:`gnprl.study.report`)."""

import sys

from .report import main

sys.exit(main(sys.argv[1:]))
