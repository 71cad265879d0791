"""Paper Fig. 9: pitch phase portraits (theta vs theta-dot) of the trims.

    python studies/fig9_pitch_phase_portraits.py [--frequencies 6.5:14:0.5] [--workers 2]
                      [--sweep-dir results/studies/sweep]

Trims every frequency (or reuses the points saved in --sweep-dir by any Fig. 8-12 script:
the first of them pays for the sweep, docs/USER_GUIDE.md#studies), writes sweep.csv / sweep.json and the
figure into the sweep folder and prints where.
"""
from _common import figure_main

from orni_exudyn.io.plots import plot_fig9

if __name__ == "__main__":
    figure_main(__doc__, plot_fig9)
