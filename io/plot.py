#!/usr/bin/python3
"""The figures of the jet erosion test: the command line of lbdem.plot (io/python/lbdem/plot.py).

Run `/usr/bin/python3 io/plot.py --help`; the same as `python3 -m lbdem.plot` or,
after the README's install into build/python, `build/python/bin/lbdem-plot`. Importing this
file gives the module's functions.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "python"))
from lbdem.plot import *  # noqa: E402,F401,F403  (for scripts that import this file)
from lbdem.plot import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
