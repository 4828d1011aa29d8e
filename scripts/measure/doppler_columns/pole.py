#!/usr/bin/python3
"""pole.py TAG... -- strand 2, a prototype of the closed-form image
correction on the 15-unit ring, from that ring's own columns only.
img.c's out/img_TAG_K.txt holds the difference integrand g(kappa) on the
240-unit ring; the 15-unit ring is every 16th column (the lattice's
kappa step, Q = 162 for kappa_max 12).  The largest P peaks of |g| on the
15-unit columns are each fitted, on the 2w + 1 columns around them, by
g(k) = (a0 + a1 k + a2 k^2) / (k - k*) (linear least squares in k*, a0,
a1, a2); the pole's images on the ring R are then in closed form,
  Im k* < 0:  -i r e^{-i k* X} z / (1 - z),   z = e^{-i k* R},
  Im k* > 0:   i r e^{-i k* X} z / (1 - z),   z = e^{+i k* R},
r = a0 + a1 k* + a2 k*^2 (the residue: the pole's part of the moving-frame
response is -i r e^{-i k* x} for x > 0, i r e^{-i k* x} for x < 0).
Prints the ring error max_{|X|<=45 m} |S_15 - S_240 - E_corr| / |alpha|
against P."""
import sys, numpy as np
def main(tag, w=4, term="dif"):
    fn = f"out/img_{tag}_K.txt"
    h = open(fn).readline().split()
    alpha = complex(float(h[2]), float(h[3])); dk = float(h[5]); L = float(h[9])
    a = np.loadtxt(fn)
    k = a[:, 0]; gmv = a[:, 1] + 1j * a[:, 2]; gqs = a[:, 3] + 1j * a[:, 4]
    # term "mov": the moving term alone, its poles fitted; the quasi-
    # stationary images taken as known exactly (point receptances at the
    # image distances in a build; here the 240-unit ring's, which equal
    # them to 1e-6 of |alpha|, img.c's split column)
    g = gmv if term == "mov" else gmv - gqs
    Q = (len(k) - 1) // 2
    s = 16; R = 15 * L
    sel = (np.round(k / dk).astype(int) % s) == 0
    ks, gs = k[sel], g[sel]
    X = np.arange(-45, 45.001, 0.25)
    E = np.exp(-1j * np.outer(X, ks)) @ gs * (s * dk / (2 * np.pi)) - np.exp(-1j * np.outer(X, k)) @ g * (dk / (2 * np.pi))
    # peaks of |g| on the ring's columns
    m = np.abs(gs)
    pk = [j for j in range(w, len(gs) - w) if m[j] >= m[j - 1] and m[j] >= m[j + 1]]
    pk.sort(key=lambda j: -m[j])
    out = [f"P 0: {np.max(np.abs(E))/abs(alpha):.1e}"]
    corr = np.zeros_like(E)
    poles = []
    for P in range(1, 9):
        if P > len(pk):
            break
        j = pk[P - 1]
        kk = ks[j - w:j + w + 1]; gg = gs[j - w:j + w + 1]; c0 = ks[j]
        x = kk - c0
        A = np.column_stack([gg, np.ones_like(x), x, x * x])
        sol, *_ = np.linalg.lstsq(A, gg * x, rcond=None)
        kst = sol[0]; r = sol[1] + sol[2] * kst + sol[3] * kst ** 2; kst = kst + c0
        if kst.imag < 0:
            z = np.exp(-1j * kst * R); corr += -1j * r * np.exp(-1j * kst * X) * z / (1 - z)
        else:
            z = np.exp(1j * kst * R); corr += 1j * r * np.exp(-1j * kst * X) * z / (1 - z)
        poles.append(f"{kst.real:+.3f}{kst.imag:+.4f}i ({abs(kst.imag)*20/np.log(10):.2f} dB/m)")
        out.append(f"P {P}: {np.max(np.abs(E - corr))/abs(alpha):.1e}")
    print(f"{tag} ({term}, w {w}): 15-unit ring error / |alpha| with the P largest peaks' poles in closed form: " + ", ".join(out))
    print("    poles: " + "; ".join(poles))
if __name__ == "__main__":
    for t in sys.argv[1:]:
        for term in ("dif", "mov"):
            for w in (3, 5):
                main(t, w, term)
