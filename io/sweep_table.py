#!/usr/bin/python3
"""A markdown table of the runs of a sweep: the command line of lbdem.sweep_table (io/python/lbdem/sweep_table.py).

Run `/usr/bin/python3 io/sweep_table.py --help`; the same as `python3 -m lbdem.sweep_table` or,
after the README's install into build/python, `build/python/bin/lbdem-sweep-table`. Importing this
file gives the module's functions.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "python"))
from lbdem.sweep_table import *  # noqa: E402,F401,F403  (for scripts that import this file)
from lbdem.sweep_table import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
