#!/usr/bin/python3
"""docs/validation.md from the validation tables: the command line of lbdem.validation_report (io/python/lbdem/validation_report.py).

Run `/usr/bin/python3 io/validation_report.py --help`; the same as `python3 -m lbdem.validation_report` or,
after the README's install into build/python, `build/python/bin/lbdem-validation-report`. Importing this
file gives the module's functions.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "python"))
from lbdem.validation_report import *  # noqa: E402,F401,F403  (for scripts that import this file)
from lbdem.validation_report import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
