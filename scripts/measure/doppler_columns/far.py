#!/usr/bin/python3
"""far.py -- strand 3: the per-Omega ring (units) of the 80 dB rule, the
slowest Bloch wave (decay.c) in Omega's window +- v kappa_max / 2 pi,
beyond the largest separation kept: all pairs (45 m), or only the pairs
whose own decay over their separation is below 80 dB ("far pairs"
dropped).  1 Hz grid (delta = f_L / 15), 2191 Omega; kappa_max 12, and the
per-band kappa_max of the 0.01 dB criterion (kproj.py)."""
import numpy as np
from kproj import per_band_b
v = 300 / 3.6; L = 5.67; fL = v / L; delta = fL / 15; ni = 2191
off = [0.0, 2.5, 17.5, 20.0, 25.0, 27.5, 42.5, 45.0]
seps = np.unique(np.round(np.abs(np.subtract.outer(off, off)).ravel(), 6))
DBM = 80.0
for case in ("ref", "mat"):
    a = np.loadtxt(f"out/decay_{case}.txt"); fd, dd = a[:, 0], a[:, 1]
    Om = (np.arange(ni) + 0.5) * delta
    for kname, kmax in (("kappa_max 12", np.full(ni, 12.0)), ("per-band kappa_max", per_band_b(Om))):
        w = v * kmax / (2 * np.pi)
        dmin = np.array([dd[(fd >= max(o - ww, 0) - 0.25) & (fd <= o + ww + 0.25) | ((fd <= ww - o + 0.25) & (o - ww < 0))].min() for o, ww in zip(Om, w)])
        reach = DBM / dmin
        all_u = (seps.max() + reach) / L
        keep = np.array([seps[seps * d < DBM].max() for d in dmin])
        far_u = (keep + reach) / L
        print(f"## {case}, {kname}: Omega whose 80 dB ring fits 7.5 / 15 / 30 units (of {ni}); all pairs: "
              f"{(all_u <= 7.5).sum()} / {(all_u <= 15).sum()} / {(all_u <= 30).sum()}; far pairs dropped: "
              f"{(far_u <= 7.5).sum()} / {(far_u <= 15).sum()} / {(far_u <= 30).sum()}")
        print("| band (Hz) | slowest wave (dB/m) | all pairs: units | far pairs dropped: kept separation (m), units |")
        for b in range(-17, 4):
            fc = 1000 * 10 ** (b / 10); lo, hi = fc * 10 ** -0.05, fc * 10 ** 0.05
            s = (Om >= lo) & (Om < hi)
            print(f"| {fc:.0f} | {dmin[s].min():.2f}-{dmin[s].max():.2f} | {all_u[s].min():.1f}-{all_u[s].max():.1f} | "
                  f"{keep[s].min():.1f}-{keep[s].max():.1f}, {far_u[s].min():.1f}-{far_u[s].max():.1f} |")
