#!/usr/bin/python3
"""scanboth.py -- aaa.py's both() over scanpole.sh's Omega: per one-third
octave the worst 15-unit ring error of the lattice's difference / |alpha|,
before and after both terms' poles' images in closed form (AAA, tol argv[1], default 1e-11,
on each term's 15-unit columns)."""
import glob, re, numpy as np
from aaa import both
import sys
TOL = float(sys.argv[1]) if len(sys.argv) > 1 else 1e-11
for case in ("mat", "ref"):
    rows = []
    for fn in glob.glob(f"out/img_sp_{case}_*_K.txt"):
        f = float(re.search(rf"sp_{case}_([0-9.]+)_K", fn).group(1))
        rows.append((f,) + both(f"sp_{case}_{f:.2f}", TOL))
    rows.sort()
    print(f"| {case} band (Hz) | Omega | 15-unit ring error, difference: now | both terms' poles in closed form | worst Omega |")
    for bb in range(-17, 4):
        fc = 1000 * 10 ** (bb / 10); lo, hi = fc * 10 ** -0.05, fc * 10 ** 0.05
        sel = [r for r in rows if lo <= r[0] < hi]
        if sel:
            w = max(sel, key=lambda r: r[2])
            print(f"| {fc:.0f} | {len(sel)} | {max(r[1] for r in sel):.1e} | {max(r[2] for r in sel):.1e} | {w[0]:.0f} |")
