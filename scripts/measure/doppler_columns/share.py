#!/usr/bin/python3
"""share.py -- do the receiver positions (so the harmonics) share the poles?
AAA poles of the moving and quasi-stationary terms at x_r = 3.115 m (between
fasteners 4 and 5), then the residues at x_r = 2.80 m (fastener 4) by one
linear least squares over the 15-unit columns with those poles fixed (every
AAA pole, plus a cubic background); the 15-unit ring error of the
difference at 2.80 m before and after."""
import numpy as np
from aaa import aaa_fit, pr
def load(tag):
    fn = f"out/img_{tag}_K.txt"; h = open(fn).readline().split()
    a = np.loadtxt(fn)
    return complex(float(h[2]), float(h[3])), float(h[5]), float(h[9]), a[:, 0], a[:, 1] + 1j * a[:, 2], a[:, 3] + 1j * a[:, 4]
for case in ("ref933", "mat42.5"):
    al1, dk, L, k, gm1, gq1 = load(f"f1_{case}")
    al0, _, _, _, gm0, gq0 = load(f"f0_{case}")
    s = 16; R = 15 * L; sel = (np.round(k / dk).astype(int) % s) == 0; ks = k[sel]; km = np.max(np.abs(ks))
    X = np.arange(-45, 45.001, 0.25)
    def E(g): return np.exp(-1j * np.outer(X, ks)) @ g[sel] * (s * dk / (2 * np.pi)) - np.exp(-1j * np.outer(X, k)) @ g * (dk / (2 * np.pi))
    def img(pol, res):
        c = np.zeros(len(X), complex)
        for p, r in zip(pol, res):
            if not np.isfinite(p) or abs(p.imag) > 0.5 or abs(p.imag) < 1e-6 or abs(p.real) > km:
                continue
            if p.imag < 0: zz = np.exp(-1j * p * R); c += -1j * r * np.exp(-1j * p * X) * zz / (1 - zz)
            else: zz = np.exp(1j * p * R); c += 1j * r * np.exp(-1j * p * X) * zz / (1 - zz)
        return c
    out = []
    cs = []
    for g1, g0 in ((gm1, gm0), (gq1, gq0)):
        z, f, w = aaa_fit(ks, g1[sel], 1e-11); pol, _ = pr(z, f, w)
        pol = pol[np.isfinite(pol)]
        x = ks / km
        A = np.column_stack([1 / (ks[:, None] - pol[None, :]), np.ones_like(x), x, x ** 2, x ** 3])
        sol, *_ = np.linalg.lstsq(A, g0[sel], rcond=None)
        fitres = np.max(np.abs(A @ sol - g0[sel])) / np.max(np.abs(g0[sel]))
        cs.append(img(pol, sol[:len(pol)])); out.append(fitres)
    Ed = E(gm0 - gq0)
    print(f"{case}, x_r = 2.80 m with the poles of x_r = 3.115 m ({len(pol)} quasi-stationary poles): columns' fit residual {out[0]:.1e} (moving), {out[1]:.1e} (quasi-stationary); "
          f"15-unit ring error / |alpha| {np.max(np.abs(Ed))/abs(al0):.1e} -> {np.max(np.abs(Ed - cs[0] + cs[1]))/abs(al0):.1e}")
