#!/usr/bin/python3
"""km.py -- strand 1 tables from km's output: per one-third octave 20-2000 Hz,
the force PSD (unit roughness, every wheel) at kappa_max against the reference
kappa (worst band |dL| dB, worst row |a/b - 1|), the receptance harmonics'
largest error (coef_err of km.c) and the smallest kappa_max in the list that
meets 0.01 dB per band and 1 % per row (and every larger kappa in the list)."""
import sys, numpy as np
KAPS = [4, 6, 8, 10, 12, 14, 16, 20, 24, 30, 40]

def load(case, k):
    a = np.loadtxt(f"out/km_{case}_{k:g}.txt")
    return a[:, 0], a[:, 1:-1], a[:, -1]

def band_int(f, s, lo, hi):
    # st_band_integral: trapezoid of the linear interpolant over [lo, hi]
    fa = np.maximum(f[:-1], lo); fb = np.minimum(f[1:], hi)
    ok = fb > fa
    sa = np.interp(fa, f, s); sb = np.interp(fb, f, s)
    return np.sum((0.5 * (sa + sb) * (fb - fa))[ok])

def free_k(fhz):
    m, E, nu, rho, I2, kap = 60.64, 206e9, 0.3, 7850.0, 3.217e-5, 0.4
    A = m / rho; G = E / (2 * (1 + nu)); kga = kap * G * A; EI = E * I2; rI = rho * I2
    w2 = (2 * np.pi * fhz) ** 2
    # (kga k2 - m w2)(EI k2 + kga - rI w2) - kga^2 k2 = 0
    a = kga * EI; b = kga * (kga - rI * w2) - m * w2 * EI - kga ** 2; c = -m * w2 * (kga - rI * w2)
    k2 = (-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)
    return np.sqrt(k2)

def main(case, ref=40, check=60):
    f, pr, _ = load(case, ref)
    _, pc, _ = load(case, check)
    bands = list(range(-17, 4))
    res = {}
    for k in KAPS + [check]:
        ff, p, ce = load(case, k)
        if k == check:
            p, pref = pr, pc   # 40 against 60: is the reference converged?
            ce = load(case, ref)[2]
        else:
            pref = pr
        rows = []
        for b in bands:
            fc = 1000 * 10 ** (b / 10); lo, hi = fc * 10 ** -0.05, fc * 10 ** 0.05
            sel = (f >= lo) & (f <= hi)
            db = max(abs(10 * np.log10(band_int(f, p[:, j], lo, hi) / band_int(f, pref[:, j], lo, hi))) for j in range(p.shape[1]))
            rr = np.max(np.abs(p[sel] / pref[sel] - 1)) if sel.any() else 0
            cm = np.max(ce[sel]) if sel.any() else 0
            rows.append((fc, db, rr, cm))
        res[k] = rows
    print(f"## {case}: force PSD against kappa_max = {ref} (the '{ref} vs {check}' column: {ref} against {check}); per band: worst dB / worst row % / coef err")
    hdr = "| band Hz | k_free(Omega) | " + " | ".join(f"{k}" for k in KAPS) + f" | {ref} vs {check} | need |"
    print(hdr); print("|" + "---|" * (len(KAPS) + 4))
    for ib, b in enumerate(bands):
        fc = res[KAPS[0]][ib][0]
        cells = []
        ok = [res[k][ib][1] <= 0.01 and res[k][ib][2] <= 0.01 for k in KAPS]
        need = None
        for i in range(len(KAPS)):
            if all(ok[i:]):
                need = KAPS[i]; break
        for k in KAPS + [check]:
            _, db, rr, cm = res[k][ib]
            cells.append(f"{db:.1e}/{100*rr:.2g}")
        print(f"| {fc:.0f} | {free_k(fc):.2f} | " + " | ".join(cells) + f" | {need} |")
    print()
    print("coefficient error max over the band (|dB|/|B_0^00|):")
    print("| band Hz | " + " | ".join(f"{k}" for k in KAPS) + f" | {ref}vs{check} |")
    for ib, b in enumerate(bands):
        print(f"| {res[KAPS[0]][ib][0]:.0f} | " + " | ".join(f"{res[k][ib][3]:.1e}" for k in KAPS + [check]) + " |")

if __name__ == "__main__":
    main(sys.argv[1])
