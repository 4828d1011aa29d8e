#!/usr/bin/python3
"""scan.py CASE -- img.c's ring tables over the scan (10 Omega per
one-third octave): per band the largest ring error / |alpha| (max over
|X| <= 45 m) of the difference as doppler.c sums it and of the split
(difference + the exact quasi-stationary images), rings 15, 20, 30 units."""
import sys, glob, re, numpy as np
case = sys.argv[1]
rows = []
for fn in glob.glob(f"out/img_sc_{case}_*_k12_S.txt"):
    f = float(re.search(rf"sc_{case}_([0-9.]+)_k12", fn).group(1))
    a = np.loadtxt(fn)
    d = {int(r[0]): r[1:] for r in a}
    rows.append((f, d))
rows.sort(key=lambda t: t[0])
print(f"| band (Hz) | {case}: difference 15 / 20 / 30 units | split 15 / 20 / 30 units | moving term alone 15 |")
print("|---|---|---|---|")
for b in range(-17, 4):
    fc = 1000 * 10 ** (b / 10); lo, hi = fc * 10 ** -0.05, fc * 10 ** 0.05
    sel = [d for f, d in rows if lo <= f < hi]
    if not sel:
        continue
    mx = lambda R, z: max(d[R][z] for d in sel)
    print(f"| {fc:.0f} | {mx(15,0):.1e} / {mx(20,0):.1e} / {mx(30,0):.1e} | {mx(15,3):.1e} / {mx(20,3):.1e} / {mx(30,3):.1e} | {mx(15,1):.1e} |")
