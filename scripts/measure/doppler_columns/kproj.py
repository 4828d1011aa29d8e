#!/usr/bin/python3
"""kproj.py -- the Green's row's lattice columns and the time model with a
kappa_max per Omega taken from km.py's per-band needs (both cases' worst)."""
import numpy as np
from kcount import count, N, fL
# one-third octave upper edges and the need (rad/m) of each band, 20..2000 Hz
# (km.py ref and mat, the larger of the two; below 20 Hz: the 20 Hz band's)
edges = [1000 * 10 ** (b / 10) * 10 ** 0.05 for b in range(-17, 4)]
need = [4, 6, 4, 4, 6, 4, 4, 4, 4, 4, 4, 4, 6, 6, 14, 8, 16, 16, 10, 10, 12]
def per_band(f):
    out = np.empty_like(f)
    for i, x in enumerate(f):
        j = np.searchsorted(edges, x)
        out[i] = need[min(j, len(need) - 1)]
    return out
def widened(f, w=N * fL):
    g = np.linspace(0, 2400, 4801); nb = per_band(g)
    return np.array([nb[(g >= x - w) & (g <= x + w)].max() for x in f])
def floor6(f):
    return np.maximum(per_band(f), 6.0)
def floor6w(f):
    return np.maximum(widened(f), 6.0)
for name, fn in [("uniform 12 (now)", lambda f: np.full_like(f, 12.0)),
                 ("uniform 16 (per-row 1 % everywhere)", lambda f: np.full_like(f, 16.0)),
                 ("per band need", per_band),
                 ("per band need, >= 6", floor6),
                 ("per band need widened by +-N f_L (sidebands)", widened),
                 ("widened, >= 6", floor6w)]:
    rows, cols, T = count(fn)
    print(f"| {name} | {rows} | {cols/1e6:.3f} M | {T:.2f} s |")
# the band criterion alone (0.01 dB per band, both cases), no row criterion
need_band = [4, 6, 4, 4, 6, 4, 4, 4, 4, 4, 4, 4, 4, 6, 6, 6, 8, 10, 10, 10, 12]
def per_band_b(f):
    out = np.empty_like(f)
    for i, x in enumerate(f):
        out[i] = need_band[min(np.searchsorted(edges, x), len(need_band) - 1)]
    return out
def widened_b(f, w=N * fL):
    g = np.linspace(0, 2400, 4801); nb = per_band_b(g)
    return np.array([nb[(g >= x - w) & (g <= x + w)].max() for x in f])
for name, fn in [("band criterion only: per band need", per_band_b),
                 ("band criterion only, widened by +-N f_L", widened_b)]:
    rows, cols, T = count(fn)
    print(f"| {name} | {rows} | {cols/1e6:.3f} M | {T:.2f} s |")
print("15-unit ring (r = 1):")
for name, fn in [("uniform 12", lambda f: np.full_like(f, 12.0)),
                 ("band criterion only: per band need", per_band_b),
                 ("band criterion only, widened", widened_b),
                 ("0.01 dB and 1 %/row: per band need", per_band),
                 ("0.01 dB and 1 %/row, widened", widened)]:
    rows, cols, T = count(fn, r=1, off=0, half=1)
    print(f"| {name} | {rows} | {cols/1e6:.3f} M | {T:.2f} s |")
