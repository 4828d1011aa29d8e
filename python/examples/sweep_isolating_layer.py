"""A design sweep from Python: the rail receptance at mid-span and the
track-bed power of the reference case for five isolating layers, plotted
with matplotlib (Debian's python3-matplotlib) or, without it, gnuplot.

    python3 python/examples/sweep_isolating_layer.py [CASE.ini] [OUT.png]
"""
import os
import subprocess
import sys
import tempfile

import numpy as np

import slabtrack

case = sys.argv[1] if len(sys.argv) > 1 else "cases/crts3_geotextile.ini"
out = sys.argv[2] if len(sys.argv) > 2 else "sweep_isolating_layer.png"
layers = [25e6, 60e6, 100e6, 300e6, 900e6]          # k_g, Pa/m
f = np.geomspace(2.0, 2000.0, 300)

c = slabtrack.load(case)
rows = []
for k in layers:
    c.set("isolating_layer.k", k)
    alpha = c.receptance(f, force_at=3.115)           # m/N
    p = c.power(f)                                     # W/Hz
    rows.append((k, np.abs(alpha), p["p_bed_w"]))
    total = np.trapz(p["p_bed_w"], f)
    print("k_g = %5.0f MPa/m: peak |alpha| %.3g m/N at %.0f Hz, "
          "P_s = %.3g W (%.0f-%.0f Hz)" % (k / 1e6, np.abs(alpha).max(),
                                           f[np.argmax(np.abs(alpha))],
                                           total, f[0], f[-1]))

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for k, a, ps in rows:
        ax[0].loglog(f, a, label="%g MPa/m" % (k / 1e6))
        ax[1].loglog(f, ps)
    ax[0].set_ylabel("|receptance| at mid-span (m/N)")
    ax[1].set_ylabel("track-bed power PSD (W/Hz)")
    ax[1].set_xlabel("frequency (Hz)")
    ax[0].legend(title="isolating layer")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
    fig.savefig(out, dpi=120)
except ImportError:
    with tempfile.NamedTemporaryFile("w", suffix=".dat", delete=False) as d:
        for k, a, ps in rows:
            for i in range(f.size):
                d.write("%g %g %g\n" % (f[i], a[i], ps[i]))
            d.write("\n\n")
    plots = ", ".join("'%s' i %d u 1:%%d w l t '%g MPa/m'" % (d.name, i, k / 1e6)
                      for i, (k, _, _) in enumerate(rows))
    script = ("set terminal pngcairo size 800,700\nset output '%s'\n"
              "set logscale xy\nset xrange [%g:%g]\nset grid\nset multiplot layout 2,1\n"
              "set ylabel '|receptance| (m/N)'\nplot %s\n"
              "set ylabel 'track-bed power PSD (W/Hz)'\n"
              "set xlabel 'frequency (Hz)'\nplot %s\nunset multiplot\n"
              % (out, f[0], f[-1], plots % ((2,) * len(rows)), plots % ((3,) * len(rows))))
    subprocess.run(["gnuplot"], input=script, text=True, check=True)
    os.unlink(d.name)
print("figure:", out)
