#!/usr/bin/python3
"""scanaaa.py -- aaa.py over scanpole.sh's Omega (AAA tol 1e-6): per
one-third octave the worst moving term's 15-unit image error / |alpha|
before and after the poles' images in closed form."""
import glob, re, io, contextlib, numpy as np
from aaa import main
for case in ("mat", "ref"):
    rows = []
    for fn in glob.glob(f"out/img_sp_{case}_*_K.txt"):
        f = float(re.search(rf"sp_{case}_([0-9.]+)_K", fn).group(1))
        with contextlib.redirect_stdout(io.StringIO()):
            b, a = main(f"sp_{case}_{f:.2f}", 1e-6)
        rows.append((f, b, a))
    rows.sort()
    print(f"| {case} band (Hz) | Omega | moving term's 15-unit images: none | AAA poles | worst Omega |")
    for bb in range(-17, 4):
        fc = 1000 * 10 ** (bb / 10); lo, hi = fc * 10 ** -0.05, fc * 10 ** 0.05
        sel = [r for r in rows if lo <= r[0] < hi]
        if sel:
            w = max(sel, key=lambda r: r[2])
            print(f"| {fc:.0f} | {len(sel)} | {max(r[1] for r in sel):.1e} | {max(r[2] for r in sel):.1e} | {w[0]:.0f} |")
