#!/usr/bin/python3
"""Tables of series.sh's output: ana.py DIR (run.csv, bench-{base,new}-R.txt)."""
import os, subprocess, sys

here = os.path.dirname(os.path.abspath(__file__))
sys.exit(subprocess.call(["/usr/bin/python3", os.path.join(here, "..", "..", "side_by_side.py"), sys.argv[1], "base", "new"]))
