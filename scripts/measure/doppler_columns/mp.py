#!/usr/bin/python3
"""mp.py TAG -- strand 2: the images' structure of the Doppler correction's
integrand at one Omega (img.c's output out/img_TAG_*.txt).
1. ring error per separation: max over |X| <= 45 m of |S_R(X) - S_long(X)|
   / |alpha(Omega)| for rings of 15, 20, 30, 60 units (S_R: the lattice sum
   of the difference integrand on the ring's kappa step, as doppler.c sums it).
2. matrix pencil of the moving-frame response of the difference, G_dif(X),
   40 <= |X| <= 200 m: (a) sampled continuously (step h), (b) on the unit
   grid X0 + j L (what the images of a ring of whole units read); the
   number of exponentials e^{-i kappa_p X} whose least-squares fit leaves
   max |G - fit| <= 1e-3 |G_dif(0)| (and <= 1e-5 |alpha|).
3. the Bloch waves' poles: where the Doppler line kappa = 2 pi (f - Omega)/v
   meets the cell's Bloch wavenumbers K(f) + 2 pi n / L (|lambda| < 1: the
   waves decaying in +X), their decay (dB/m) at f and Doppler-corrected,
   Im K / (1 - v dRe K/d omega)."""
import sys, numpy as np
from km import free_k
DB = 20 / np.log(10)

def load(tag):
    fn = f"out/img_{tag}_G.txt"
    h = open(fn).readline().split()
    get = lambda k: float(h[h.index(k) + 1])
    alpha = complex(get("alpha"), float(h[h.index("alpha") + 2]))
    a = np.loadtxt(fn)
    X = a[:, 0]; gd = a[:, 5] + 1j * a[:, 6]
    return dict(X=X, gd=gd, alpha=alpha, v=get("v"), L=get("L"),
                Om=get("Omega"), kmax=get("kmax"))

def pencil(y, M, Lp=None, svd=None):
    n = len(y); Lp = Lp or n // 3
    if svd is None:
        Y = np.array([y[i:i + Lp + 1] for i in range(n - Lp)])
        svd = np.linalg.svd(Y, full_matrices=False)
    U, s, Vh = svd
    V = Vh[:M].T  # the row space: Vh rows are combinations of (z_p^k)_k
    z = np.linalg.eigvals(np.linalg.pinv(V[:-1]) @ V[1:])
    A = np.vander(z, n, increasing=True).T
    c, *_ = np.linalg.lstsq(A, y, rcond=None)
    return z, c, np.max(np.abs(A @ c - y)), s

def fits(y, h, ref0, alpha, Ms):
    out = []
    n = len(y); Lp = min(n // 3, 400)
    Y = np.array([y[i:i + Lp + 1] for i in range(n - Lp)])
    svd = np.linalg.svd(Y, full_matrices=False)
    for M in Ms:
        if M >= Lp:
            break
        z, c, res, s = pencil(y, M, Lp, svd)
        out.append((M, res / ref0, res / abs(alpha), z, c))
    return out

def main(tag):
    d = load(tag)
    X, gd, alpha, v, L = d["X"], d["gd"], d["alpha"], d["v"], d["L"]
    g0 = abs(gd[np.argmin(abs(X))])
    print(f"### {tag}: Omega {d['Om']:g} Hz, kappa_max {d['kmax']:g}, |alpha| {abs(alpha):.3e}, |G_dif(0)|/|alpha| {g0/abs(alpha):.3g}")
    S = np.loadtxt(f"out/img_{tag}_S.txt")
    print("  ring (units): ring error / |alpha| of the difference (doppler.c) / moving term / quasi-stationary term / split (difference + exact quasi-stationary images)")
    for row in S:
        print(f"    {int(row[0])}: {row[1]:.1e} / {row[2]:.1e} / {row[3]:.1e} / {row[4]:.1e}")
    h = X[1] - X[0]
    for side, sgn in (("X > 0", 1), ("X < 0", -1)):
        # (a) continuous, step hc
        hc = 0.1 if d["kmax"] <= 15 else 0.05
        st = int(round(hc / h)); hc = st * h
        idx = np.where((sgn * X >= 40 - 1e-9) & (sgn * X <= 200 + 1e-9))[0]
        idx = idx[::st] if sgn > 0 else idx[::-1][::st]
        y = gd[idx]
        fa = fits(y, hc, g0, alpha, [1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64])
        line = ", ".join(f"{M}: {r0:.1e}" for M, r0, ra, z, c in fa)
        print(f"  {side}, continuous (h {hc} m, {len(y)} samples): residual / |G_dif(0)| by number of exponentials: {line}")
        ok = [M for M, r0, ra, z, c in fa if r0 <= 1e-3]
        oka = [M for M, r0, ra, z, c in fa if ra <= 1e-5]
        print(f"    fewest for 1e-3 |G_dif(0)|: {ok[0] if ok else '> ' + str(fa[-1][0])}; for 1e-5 |alpha|: {oka[0] if oka else '> ' + str(fa[-1][0])}")
        # the dominant exponentials of the 8-term fit (or the fewest that pass)
        Mshow = ok[0] if ok and ok[0] <= 8 else 8
        for M, r0, ra, z, c in fa:
            if M == Mshow:
                kap = sgn * 1j * np.log(z) / hc   # e^{-i kappa X}: z = e^{-i kappa sgn h}
                amp = np.abs(c) / g0
                o = np.argsort(-amp)
                print(f"    {M}-term fit, kappa_p (rad/m) / decay (dB/m) / |c_p|/|G_dif(0)| at |X| = 40 m:")
                print("      " + "; ".join(f"{kap[i].real:+.3f} / {-sgn*kap[i].imag*DB:.3f} / {amp[i]:.1e}" for i in o))
        # (b) the unit grid X0 + j L for a few X0
        worst = {}
        for x0 in np.arange(40, 40 + L, L / 6):
            xsj = sgn * (x0 + L * np.arange(0, int((200 - x0) / L) + 1))
            ij = [np.argmin(abs(X - x)) for x in xsj]
            y = gd[ij]
            for M in [1, 2, 3, 4, 5, 6]:
                if M >= len(y) // 2:
                    break
                z, c, res, s = pencil(y, M, Lp=len(y) // 2)
                worst[M] = max(worst.get(M, 0), res / g0)
        print(f"  {side}, unit grid (6 offsets X0 in [40, 45.7) m, {len(y)} samples each): worst residual / |G_dif(0)|: " +
              ", ".join(f"{M}: {w:.1e}" for M, w in worst.items()))
    # Bloch poles
    B = np.loadtxt(f"out/img_{tag}_B.txt")
    f = B[:, 0]; K = B[:, 1::2] + 1j * B[:, 2::2]
    Om = d["Om"]
    print("  Bloch poles (waves decaying in +X: Im K < 0), where the Doppler line meets K + 2 pi n/L:")
    for which in ("slow", "fast"):
        Ks = []
        for row in K:
            dec = row[np.imag(row) < 0]
            dec = dec[np.argsort(-np.imag(dec))]  # slow first
            Ks.append(dec[0] if which == "slow" else dec[-1])
        Ks = np.array(Ks)
        kl = 2 * np.pi * (f - Om) / v
        per = 2 * np.pi / L
        diff = np.mod(kl - Ks.real + per / 2, per) - per / 2
        cr = np.where((np.sign(diff[:-1]) != np.sign(diff[1:])) & (np.abs(diff[:-1] - diff[1:]) < per / 2))[0]
        items = []
        for i in cr:
            t = diff[i] / (diff[i] - diff[i + 1])
            fs = f[i] + t * (f[i + 1] - f[i]); ks = kl[i] + t * (kl[i + 1] - kl[i])
            im = Ks[i].imag + t * (Ks[i + 1].imag - Ks[i].imag)
            dKr = (np.unwrap(Ks.real * L)[min(i + 1, len(f) - 1)] - np.unwrap(Ks.real * L)[max(i - 1, 0)]) / L / (f[min(i + 1, len(f) - 1)] - f[max(i - 1, 0)])
            fac = 1 / (1 - v * dKr / (2 * np.pi))
            items.append((fs, ks, -im * DB, -im * DB * fac))
        i0 = np.argmin(abs(f - Om))
        kf = free_k(Om)
        near = sorted(items, key=lambda t: min(abs(t[1] - kf), abs(t[1] + kf)))[:4]
        slow = sorted(items, key=lambda t: t[3])[:3]
        print(f"    {which} wave at Omega: folded K {Ks[i0].real:+.3f} rad/m, decay {-Ks[i0].imag*DB:.3f} dB/m; {len(items)} poles on the line;"
              f" the four nearest +-k_free(Omega) = +-{kf:.2f} (f Hz, kappa, decay at f, Doppler-corrected): " +
              "; ".join(f"{a:.0f}, {b:+.2f}, {c:.2f}, {e:.2f}" for a, b, c, e in near) +
              "; the slowest three: " + "; ".join(f"{a:.0f}, {b:+.2f}, {c:.2f}, {e:.2f}" for a, b, c, e in slow))

if __name__ == "__main__":
    for t in sys.argv[1:]:
        main(t)
