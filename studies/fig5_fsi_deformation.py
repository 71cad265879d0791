"""Paper Fig. 5: deformed main wing with and without FSI at 12 Hz, fuselage held at 3.21 deg.

    python studies/fig5_fsi_deformation.py [--frequency 12] [--pitch 3.21] [--speed 4] [--out DIR]

The FSI on/off pair of runs also gives Fig. 6; this script is the same run as
fig5_fig6_fsi.py (both figures, the CSV of the histories and fsi_compare.json are written).
"""
import runpy
from pathlib import Path

if __name__ == "__main__":
    runpy.run_path(str(Path(__file__).with_name("fig5_fig6_fsi.py")), run_name="__main__")
