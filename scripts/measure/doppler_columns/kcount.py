#!/usr/bin/python3
"""kcount.py -- replay of doppler.c's row_columns / row_samples rules (main
cf0476d) on the Green's row's lattice (reference case, 300 km/h, 1 Hz grid:
delta = f_L/15, r = 2, sk = 1, off = 1, mirror-symmetric cell, full path)
with a kappa_max per Omega: Q_k = floor(kmax(Omega_k) / dk) for the kept
Omega_k.  A row solves the hull of the columns its quasi-stationary term
(|q| <= Q of its own Omega), its moving terms (Omega_{i-q}: |q| <= Q_{i-q})
and its mirrored terms (Omega_{q-i}: |q| <= Q_{q-i}) use; rows between the
kept Omega one residue mod r; with the mirror kappa >= 0 only, up to
max(qb, -q0).  Prints rows, columns solved and the time model
T = F + c * columns (F = 2.07 s, c = 2.53 s per million columns, docs/MOVING.md
session 9)."""
import numpy as np
v = 300 / 3.6; L = 5.67; fL = v / L; msub = 15; delta = fL / msub
nk = int(np.floor(2000 / delta - 0.5)) + 1; N = 10; ni = nk + N * msub
F0, C1 = 2.07, 2.53

def count(kmax_of, Qmax=None, flim=2500.0, r=2, off=1, half=0, sk=1):
    """kmax_of(Omega_hz array) -> kappa_max per Omega; the lattice (r, off,
    half): r = 2, off 1, rows j delta/2 (now, 30 units); r = 1, half 1, rows
    (i + 1/2) delta (15 units)."""
    dd = delta / r; dk = 2 * np.pi * dd * sk / v
    ni_in = r * (ni - 1) + off + 1
    ks = np.arange(ni)
    Qk = np.floor(kmax_of((ks + 0.5) * delta) / dk).astype(int)
    Qg = Qk.max() if Qmax is None else Qmax
    n_rows = min(int(np.floor(flim / dd - (0.5 if half else 0))) + 1, ni_in + Qg * sk)
    # per row index i: kept? its Q
    Qrow = np.full(n_rows + 2 * Qg + 10, -1, dtype=int)  # Q of a kept row, -1 not kept
    for k in range(ni):
        Qrow[k * r + off] = Qk[k]
    q = np.arange(-Qg, Qg + 1)
    rows = cols = 0
    for i in range(n_rows):
        kept = (i >= off and i < ni_in and (i - off) % r == 0)
        use = np.zeros(q.size, bool)
        if kept:
            use |= (np.abs(q) <= Qrow[i]) & (q < n_rows - i)
        j = i - q                   # moving terms of Omega at row j
        ok = (j >= 0) & (j < ni_in)
        jj = np.where(ok, j, 0)
        use |= ok & (Qrow[jj] >= np.abs(q))
        jm = q - i - half           # mirrored terms
        okm = (jm >= 0) & (jm < ni_in)
        jjm = np.where(okm, jm, 0)
        mir = okm & (Qrow[jjm] >= np.abs(q))
        use |= mir
        if not use.any():
            continue
        qa, qb = q[use].min(), q[use].max()
        mirrored = mir.any() and (2 * off + half) % r != 0
        q0, step = qa, 1
        if r > 1 and not kept and not mirrored:
            q0 = qa
            while ((i - q0 * sk - off) % r) != 0:
                q0 += 1
            step = r
        if q0 > qb:
            continue
        nq = (qb - q0) // step + 1
        if q0 < 0 and (2 * q0) % step == 0:    # row_mirrored: kappa >= 0 only
            qm = max(qb, -q0)
            qs = q0 + step * ((-q0 + step - 1) // step)
            nsol = (qm - qs) // step + 1
        else:
            nsol = nq
        rows += 1; cols += nsol
    return rows, cols, F0 + C1 * cols / 1e6

if __name__ == "__main__":
    import sys
    rows, cols, T = count(lambda f: np.full_like(f, 12.0))
    print(f"uniform 12 rad/m: rows {rows} columns {cols} T {T:.2f} s (session 9: 4706 rows, 1.093 M columns)")
    rows, cols, T = count(lambda f: np.full_like(f, 12.0), r=1, off=0, half=1)
    print(f"uniform 12 rad/m, r = 1 (15 units): rows {rows} columns {cols} T {T:.2f} s (session 9: 2353 rows, 370 336 columns)")
