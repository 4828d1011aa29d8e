"""The package's tests compare every call with the CLI's CSV for the same
case (`make test` sets SLABTRACK_LIBRARY and SLABTRACK_CLI to the build)."""
import os
import subprocess

import numpy as np
import pytest

TOP = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
REF = os.path.join(TOP, "cases", "crts3_geotextile.ini")


def cli_csv(tmp_path, *args):
    """Run the CLI, return its CSV as {column: numpy array} (text columns
    as str arrays)."""
    exe = os.environ.get("SLABTRACK_CLI", os.path.join(TOP, "build",
                                                       "slabtrack"))
    out = tmp_path / ("cli%d.csv" % len(list(tmp_path.iterdir())))
    subprocess.run([exe] + [str(a) for a in args] + ["-o", str(out)],
                   check=True, cwd=TOP)
    rows = [ln.rstrip("\n").split(",") for ln in open(out)
            if not ln.startswith("#")]
    cols = {}
    for j, name in enumerate(rows[0]):
        vals = [r[j] for r in rows[1:]]
        try:
            cols[name] = np.array([float(v) for v in vals])
        except ValueError:
            cols[name] = np.array(vals)
    return cols


def close(name, got, want, rtol, atol=0.0):
    """Assert and print what was compared and the largest error."""
    got, want = np.asarray(got), np.asarray(want)
    assert got.shape == want.shape, "%s: %s vs %s" % (name, got.shape,
                                                     want.shape)
    fin = np.isfinite(want)
    assert np.array_equal(fin, np.isfinite(got)), name + ": non-finite"
    assert np.array_equal(got[~fin], want[~fin]), name + ": inf/nan differ"
    err = np.abs(got[fin] - want[fin])
    lim = atol + rtol * np.abs(want[fin])
    worst = float(np.max(err / np.maximum(lim, 1e-300))) if err.size else 0
    print("%-28s %4d values, max |error| %.3g, %.3g of the tolerance "
          "(rtol %g, atol %g)" % (name, want.size, float(err.max(initial=0)),
                                  worst, rtol, atol))
    assert worst <= 1.0, name


@pytest.fixture
def ref():
    return REF
