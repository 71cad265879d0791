"""python -m orni_exudyn.cli"""
import sys

from orni_exudyn.cli import main

sys.exit(main())
