#!/usr/bin/python3
"""mp2.py TAG... -- strand 2, the terms apart: matrix-pencil fits of the
moving term G_mov and the quasi-stationary term G_qs (img.c's G file) over
40 <= |X| <= 200 m on the unit grid X0 + jL (6 offsets X0) and continuously
(step h), residual max |G - fit| / |alpha|; the quasi-stationary term's
tail on the unit grid is exactly the cell's Bloch waves (2 a direction for
the symmetric line: the check of the method)."""
import sys, numpy as np
from mp import load, pencil, DB

def unit_grid(X, g, sgn, L, Ms, alpha):
    worst = {}
    zs = {}
    for x0 in np.arange(40, 40 + L, L / 6):
        xsj = sgn * (x0 + L * np.arange(0, int((200 - x0) / L) + 1))
        ij = [np.argmin(abs(X - x)) for x in xsj]
        y = g[ij]
        for M in Ms:
            if M >= len(y) // 2:
                break
            z, c, res, s = pencil(y, M, Lp=len(y) // 2)
            worst[M] = max(worst.get(M, 0), res / abs(alpha))
            if x0 == 40:
                zs[M] = (z, c)
    return worst, zs

def main(tag):
    d = load(tag)
    a = np.loadtxt(f"out/img_{tag}_G.txt")
    X = a[:, 0]; gm = a[:, 1] + 1j * a[:, 2]; gq = a[:, 3] + 1j * a[:, 4]
    alpha, L = d["alpha"], d["L"]
    print(f"### {tag}: terms apart, residual / |alpha| ({abs(alpha):.2e})")
    for name, g in (("moving", gm), ("quasi-stationary", gq)):
        for side, sgn in (("X > 0", 1), ("X < 0", -1)):
            sel = (sgn * X >= 40) & (sgn * X <= 200)
            env = np.max(np.abs(g[sel & (np.abs(X) < 41)])) / abs(alpha)
            w, zs = unit_grid(X, g, sgn, L, [1, 2, 3, 4, 5, 6, 8], alpha)
            s = ", ".join(f"{M}: {r:.1e}" for M, r in w.items())
            print(f"  {name}, {side}: |G(40 m)|/|alpha| {env:.1e}; unit grid, by number of exponentials: {s}")
            for M in (2, 4):
                if M in zs:
                    z, c = zs[M]
                    kap = sgn * 1j * np.log(z) / L
                    o = np.argsort(-np.abs(c))
                    print(f"    {M} terms: folded kappa (rad/m) / decay (dB/m) / |c|/|alpha|: " +
                          "; ".join(f"{kap[i].real:+.3f} / {-sgn*kap[i].imag*DB:.3f} / {abs(c[i])/abs(alpha):.1e}" for i in o))

if __name__ == "__main__":
    for t in sys.argv[1:]:
        main(t)
