#!/usr/bin/python3
"""scanpole.py -- pole2.py's prototype over scanpole.sh's Omega: per
one-third octave the worst 15-unit image error of the moving term / |alpha|
before and after the P = 2 and P = 3 largest peaks' poles (w = 4)."""
import glob, re, numpy as np
from pole2 import run
for case in ("mat", "ref"):
    rows = []
    for fn in glob.glob(f"out/img_sp_{case}_*_K.txt"):
        f = float(re.search(rf"sp_{case}_([0-9.]+)_K", fn).group(1))
        res, _ = run(f"sp_{case}_{f:.2f}", 4, 3)
        rows.append((f, res[0], res[2] if len(res) > 2 else np.nan, res[3] if len(res) > 3 else np.nan))
    rows.sort()
    print(f"| {case} band (Hz) | Omega | moving term's 15-unit images: none | P = 2 | P = 3 | worst Omega |")
    for b in range(-17, 4):
        fc = 1000 * 10 ** (b / 10); lo, hi = fc * 10 ** -0.05, fc * 10 ** 0.05
        sel = [r for r in rows if lo <= r[0] < hi]
        if not sel:
            continue
        w = max(sel, key=lambda r: r[3])
        print(f"| {fc:.0f} | {len(sel)} | {max(r[1] for r in sel):.1e} | {max(r[2] for r in sel):.1e} | {max(r[3] for r in sel):.1e} | {w[0]:.0f} |")
