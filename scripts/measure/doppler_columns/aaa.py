#!/usr/bin/python3
"""aaa.py TAG... -- the moving term's poles and residues from the 15-unit
ring's own columns by a global rational fit (the AAA algorithm of
Nakatsukasa, Sete & Trefethen 2018, written out here with numpy) instead
of pole2.py's local one; every pole within 0.5 rad/m of the real axis has
its images summed in closed form (pole.py's formula).  Prints the moving
term's 15-unit image error / |alpha| before and after, and the fit's
relative residual on the columns."""
import sys, glob, re, numpy as np

def aaa_fit(Z, F, tol=1e-9, mmax=100):
    """AAA: greedy support points, barycentric weights from the Loewner
    matrix's smallest singular vector; stops at max |F - r| <= tol max |F|."""
    J = np.ones(len(Z), bool); z = []; f = []; cols = []
    R = np.full(len(Z), F.mean())
    for m in range(min(mmax, len(Z) // 2)):
        j = int(np.argmax(np.abs(F - R) * J))
        z.append(Z[j]); f.append(F[j]); J[j] = False
        c = np.zeros(len(Z), complex); c[J] = 1 / (Z[J] - Z[j]); cols.append(c)
        C = np.array(cols).T
        Sf = np.array(f)
        A = (F[:, None] * C - C * Sf[None, :])[J]
        _, _, Vh = np.linalg.svd(A, full_matrices=False)
        w = Vh[-1].conj()
        R = F.copy(); R[J] = (C[J] @ (w * Sf)) / (C[J] @ w)
        if np.max(np.abs(F - R)) <= tol * np.max(np.abs(F)):
            break
    return np.array(z), np.array(f), w

def pr(z, f, w):
    """Poles (zeros of sum w_k/(x - z_k), the arrowhead pencil by shift and
    invert) and residues N(p)/D'(p)."""
    n = len(z)
    E = np.zeros((n + 1, n + 1), complex); E[0, 1:] = w; E[1:, 0] = 1; E[1:, 1:] = np.diag(z)
    B = np.eye(n + 1, dtype=complex); B[0, 0] = 0
    sig = 0.1234 + 0.0567j
    mu = np.linalg.eigvals(np.linalg.solve(E - sig * B, B))
    mu = mu[np.abs(mu) > 1e-13]
    pol = sig + 1 / mu
    res = np.array([np.sum(w * f / (p - z)) / (-np.sum(w / (p - z) ** 2)) for p in pol])
    return pol, res

def main(tag, tol):
    fn = f"out/img_{tag}_K.txt"
    h = open(fn).readline().split()
    alpha = complex(float(h[2]), float(h[3])); dk = float(h[5]); L = float(h[9])
    a = np.loadtxt(fn)
    k = a[:, 0]; g = a[:, 1] + 1j * a[:, 2]
    s = 16; R = 15 * L
    sel = (np.round(k / dk).astype(int) % s) == 0
    ks, gs = k[sel], g[sel]
    X = np.arange(-45, 45.001, 0.25)
    E = np.exp(-1j * np.outer(X, ks)) @ gs * (s * dk / (2 * np.pi)) - np.exp(-1j * np.outer(X, k)) @ g * (dk / (2 * np.pi))
    z, f, w = aaa_fit(ks, gs, tol)
    pol, res = pr(z, f, w)
    corr = np.zeros_like(E); used = 0
    for p, r in zip(pol, res):
        if not np.isfinite(p) or abs(p.imag) > 0.5 or abs(p.imag) < 1e-6:
            continue
        used += 1
        if p.imag < 0:
            zz = np.exp(-1j * p * R); corr += -1j * r * np.exp(-1j * p * X) * zz / (1 - zz)
        else:
            zz = np.exp(1j * p * R); corr += 1j * r * np.exp(-1j * p * X) * zz / (1 - zz)
    print(f"{tag} (AAA tol {tol:g}, {len(z)} support points, {used} poles used): moving term's 15-unit images / |alpha| "
          f"{np.max(np.abs(E))/abs(alpha):.1e} -> {np.max(np.abs(E - corr))/abs(alpha):.1e}")
    return np.max(np.abs(E)) / abs(alpha), np.max(np.abs(E - corr)) / abs(alpha)

if __name__ == "__main__":
    tags = sys.argv[1:]
    for t in tags:
        for tol in (1e-6, 1e-9, 1e-12):
            main(t, tol)

def images(ks, gs, X, R, tol):
    z, f, w = aaa_fit(ks, gs, tol)
    pol, res = pr(z, f, w)
    corr = np.zeros(len(X), complex)
    km = np.max(np.abs(ks))
    for p, r in zip(pol, res):
        # poles beyond the sampled range model the cut's ends, not waves
        if not np.isfinite(p) or abs(p.imag) > 0.5 or abs(p.imag) < 1e-6 or abs(p.real) > km:
            continue
        if p.imag < 0:
            zz = np.exp(-1j * p * R); corr += -1j * r * np.exp(-1j * p * X) * zz / (1 - zz)
        else:
            zz = np.exp(1j * p * R); corr += 1j * r * np.exp(-1j * p * X) * zz / (1 - zz)
    return corr

def both(tag, tol=1e-6):
    """The lattice's difference (moving - quasi-stationary) on the 15-unit
    ring with both terms' pole images in closed form (AAA on each term's
    15-unit columns): what a build would leave, the cut's ripple cancelling
    between the terms as in doppler.c's sum."""
    fn = f"out/img_{tag}_K.txt"
    h = open(fn).readline().split()
    alpha = complex(float(h[2]), float(h[3])); dk = float(h[5]); L = float(h[9])
    a = np.loadtxt(fn)
    k = a[:, 0]; gm = a[:, 1] + 1j * a[:, 2]; gq = a[:, 3] + 1j * a[:, 4]
    s = 16; R = 15 * L
    sel = (np.round(k / dk).astype(int) % s) == 0
    X = np.arange(-45, 45.001, 0.25)
    g = gm - gq
    E = np.exp(-1j * np.outer(X, k[sel])) @ g[sel] * (s * dk / (2 * np.pi)) - np.exp(-1j * np.outer(X, k)) @ g * (dk / (2 * np.pi))
    cm = images(k[sel], gm[sel], X, R, tol); cq = images(k[sel], gq[sel], X, R, tol)
    return np.max(np.abs(E)) / abs(alpha), np.max(np.abs(E - cm + cq)) / abs(alpha)
