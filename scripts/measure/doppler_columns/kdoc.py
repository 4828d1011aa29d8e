#!/usr/bin/python3
"""kdoc.py -- km.py's results as the compact table of docs/MOVING.md."""
import numpy as np
from km import load, band_int, free_k, KAPS
def table(case, ref=40):
    f, pr, _ = load(case, ref)
    out = {}
    for k in KAPS + [60]:
        _, p, _ = load(case, k)
        a, b = (pr, p) if k == 60 else (p, pr)
        rows = []
        for bnd in range(-17, 4):
            fc = 1000 * 10 ** (bnd / 10); lo, hi = fc * 10 ** -0.05, fc * 10 ** 0.05
            sel = (f >= lo) & (f <= hi)
            db = max(abs(10 * np.log10(band_int(f, a[:, j], lo, hi) / band_int(f, b[:, j], lo, hi))) for j in range(a.shape[1]))
            rr = np.max(np.abs(a[sel] / b[sel] - 1))
            rows.append((fc, db, rr))
        out[k] = rows
    return out
def need(t, ib, row=True):
    ok = [t[k][ib][1] <= 0.01 and (not row or t[k][ib][2] <= 0.01) for k in KAPS]
    for i in range(len(KAPS)):
        if all(ok[i:]):
            return KAPS[i]
R, M = table("ref"), table("mat")
show = [4, 8, 12, 16, 24]
print("| band (Hz) | k_free (rad/m) | " + " | ".join(f"ref, {k}: dB / row %" for k in show) + " | need ref / mat: 0.01 dB and 1 % | 0.01 dB alone | ref 40 vs 60 |")
print("|---" * (len(show) + 5) + "|")
for ib in range(21):
    fc = R[4][ib][0]
    cells = " | ".join(f"{R[k][ib][1]:.1e} / {100*R[k][ib][2]:.2g}" for k in show)
    print(f"| {fc:.0f} | {free_k(fc):.2f} | {cells} | {need(R, ib)} / {need(M, ib)} | {need(R, ib, False)} / {need(M, ib, False)} | {R[60][ib][1]:.1e} / {100*R[60][ib][2]:.2g} |")
