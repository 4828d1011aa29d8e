#!/usr/bin/python3
"""pole2.py TAG... -- as pole.py, but each of the P largest peaks of the
moving term on the 15-unit columns is fitted, on its 2w + 1 columns, by two
poles, g(x) = (a0 + a1 x + a2 x^2 + a3 x^3) / ((x - p1)(x - p2)), x = k - k_peak
(linear least squares in s = p1 + p2, t = p1 p2, a0..a3); a pole is kept if
it lies within the window and within 0.5 rad/m of the real axis.  The
quasi-stationary images are taken as known exactly (pole.py's note), so the
error printed is the moving term's images after the correction."""
import sys, numpy as np
def run(tag, w, Pmax=6, term="mov"):
    fn = f"out/img_{tag}_K.txt"
    h = open(fn).readline().split()
    alpha = complex(float(h[2]), float(h[3])); dk = float(h[5]); L = float(h[9])
    a = np.loadtxt(fn)
    k = a[:, 0]; g = a[:, 1] + 1j * a[:, 2]
    if term == "dif":
        g = g - (a[:, 3] + 1j * a[:, 4])
    s = 16; R = 15 * L
    sel = (np.round(k / dk).astype(int) % s) == 0
    ks, gs = k[sel], g[sel]
    X = np.arange(-45, 45.001, 0.25)
    E = np.exp(-1j * np.outer(X, ks)) @ gs * (s * dk / (2 * np.pi)) - np.exp(-1j * np.outer(X, k)) @ g * (dk / (2 * np.pi))
    m = np.abs(gs)
    pk = [j for j in range(w, len(gs) - w) if m[j] >= m[j - 1] and m[j] >= m[j + 1]]
    pk.sort(key=lambda j: -m[j])
    res = [np.max(np.abs(E)) / abs(alpha)]
    corr = np.zeros_like(E); poles = []
    for P in range(1, Pmax + 1):
        if P > len(pk):
            break
        j = pk[P - 1]
        x = ks[j - w:j + w + 1] - ks[j]; gg = gs[j - w:j + w + 1]
        A = np.column_stack([gg * x, -gg, np.ones_like(x), x, x ** 2, x ** 3])
        sol, *_ = np.linalg.lstsq(A, gg * x * x, rcond=None)
        S, T = sol[0], sol[1]; num = sol[2:]
        pr = np.roots([1, -S, T])
        for i, p in enumerate(pr):
            q = pr[1 - i]
            if abs(p.real) > w * (ks[1] - ks[0]) or abs(p.imag) > 0.5:
                continue
            r = np.polyval(num[::-1], p) / (p - q)
            kst = p + ks[j]
            if kst.imag < 0:
                z = np.exp(-1j * kst * R); corr += -1j * r * np.exp(-1j * kst * X) * z / (1 - z)
            else:
                z = np.exp(1j * kst * R); corr += 1j * r * np.exp(-1j * kst * X) * z / (1 - z)
            poles.append(f"{kst.real:+.3f}{kst.imag:+.4f}i ({abs(kst.imag)*20/np.log(10):.2f} dB/m)")
        res.append(np.max(np.abs(E - corr)) / abs(alpha))
    return res, poles
if __name__ == "__main__":
    for t in sys.argv[1:]:
        for w in (4, 6):
            res, poles = run(t, w)
            print(f"{t} (w {w}): moving term's 15-unit images / |alpha| after the P largest peaks (2 poles each): " +
                  ", ".join(f"P {i}: {r:.1e}" for i, r in enumerate(res)))
            print("    poles: " + "; ".join(poles[:6]))
