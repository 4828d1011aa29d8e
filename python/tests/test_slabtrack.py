"""slabtrack's Python package against the CLI's CSV for the same case, and
against identities that do not need the CLI (reciprocity, passivity)."""
import configparser

import numpy as np
import pytest

import slabtrack
from conftest import REF, cli_csv, close

GRID = ["--fmin", 10, "--fmax", 500, "--df", 10]
F = np.arange(10.0, 501.0, 10.0)
# CSV precision: %.9e (relative 5e-10), levels %.4f, modes %.4f/%.5f.
RT = 2e-9


def test_version():
    assert slabtrack.version() == "0.4.0"


def test_receptance_symmetric_after_set(tmp_path):
    c = slabtrack.load(REF)
    c.set("isolating_layer.k", "60MPa/m")
    a = c.receptance(F, force_at=3.115, response_at=3.115)
    want = cli_csv(tmp_path, "receptance", REF, "--force-at", 3.115,
                   "--set", "isolating_layer.k=60MPa/m", *GRID)
    assert a.dtype == complex and a.shape == F.shape
    close("receptance re (k=60MPa/m)", a.real, want["re"], RT)
    close("receptance im (k=60MPa/m)", a.imag, want["im"], RT)


def test_receptance_single_cross_rail(tmp_path):
    c = slabtrack.load(REF)
    a = c.receptance(F, force_at=2.80, response_at=2.80, loading="single",
                     response_rail="right")
    want = cli_csv(tmp_path, "receptance", REF, "--force-at", 2.80,
                   "--response-at", 2.80, "--loading", "single",
                   "--response-rail", "right", *GRID)
    close("cross-rail receptance re", a.real, want["re"], RT)
    close("cross-rail receptance im", a.imag, want["im"], RT)


def test_receptance_reciprocity_and_passivity():
    c = slabtrack.load(REF)
    xy = c.receptance(F, force_at=1.0, response_at=3.115)
    yx = c.receptance(F, force_at=3.115, response_at=1.0)
    close("reciprocity a(x,y) - a(y,x)", xy - yx, np.zeros(F.size), 0,
          1e-10 * np.abs(xy).max())
    d = c.receptance(F, force_at=3.115)
    print("max Im alpha at the driving point: %.3g m/N" % d.imag.max())
    assert np.all(d.imag <= 0)


def test_force(tmp_path):
    c = slabtrack.load(REF)
    got = c.force(F)
    want = cli_csv(tmp_path, "force", REF, *GRID)
    assert list(got) == list(want)
    for k in want:
        close("force " + k, got[k], want[k], RT)


def test_force_moving(tmp_path):
    """The binding against the CLI: the physics of the moving formulation
    is checked in tests/test_moving*.c (closed form of the smeared track)
    and against the time domain (tests/test_timedomain.c)."""
    c = slabtrack.load(REF)
    grid = ["--fmin", 10, "--fmax", 200, "--df", 2]
    got = c.force_moving(np.arange(10.0, 200.5, 2.0))
    want = cli_csv(tmp_path, "force", REF, "--formulation", "moving", *grid)
    cols = [k for k in got if k != "parametric"]
    assert cols == list(want)
    for k in want:
        # the CLI prints frequencies with %.6g: relative 5e-6
        close("moving force " + k, got[k], want[k], RT if k != "freq_hz"
              else 5e-6)
    lines = got["parametric"]["lines_n"]
    print("parametric: f_L = %.4f Hz, %d lines, v/d line of wheel 1 %.1f N"
          % (got["parametric"]["f_l_hz"], lines.shape[0], lines[8, 0]))
    assert lines.shape == (10, 8) and np.all(np.isfinite(lines))


def test_moving_memory(tmp_path):
    """The estimate's lattice against the closed form of the moving grid
    (docs/MOVING.md "Memory"), and its total against the CLI's refusal
    of the same run (--max-memory below it prints the estimate)."""
    import os
    import re
    import subprocess
    c = slabtrack.load(REF, sets=["solver.fmin=20", "solver.fmax=200",
                                  "solver.df=1"])
    m1 = c.moving_memory(threads=1)
    m2 = c.moving_memory(threads=2)
    # the lattice from the case alone: f_L = v/L_u, delta = f_L/round(f_L/df)
    fl = c.get("vehicle.speed") / c.period()
    msub = np.floor(fl / 1.0 + 0.5)
    nk = np.floor(200.0 / (fl / msub) - 0.5) + 1
    N, nw = m1["harmonics"], 8
    ni = nk + N * msub
    want = 16.0 * (ni * (4 * N + 1) * nw ** 2 + ni * nw ** 2 +
                   nk * nw * (2 * N + 1))
    close("frequencies", m1["frequencies"], ni, 0.0)
    close("lattice bytes", m1["lattice"], want, 1e-12)
    close("bytes = 18 MB + lattice + largest step", m1["bytes"],
          18e6 + m1["lattice"] + max(m1["doppler"], m1["hill"],
                                     m1["parametric"]), 1e-12)
    assert m2["threads"] == 2 and m2["doppler"] > m1["doppler"]
    assert m1["key"] == "solver.df" and m1["ring"] >= 12
    exe = os.environ.get("SLABTRACK_CLI", os.path.join(
        os.path.dirname(REF), "..", "build", "slabtrack"))
    env = dict(os.environ, OMP_NUM_THREADS="1")
    r = subprocess.run([exe, "force", REF, "--formulation", "moving",
                        "--set", "solver.fmin=20", "--set", "solver.fmax=200",
                        "--set", "solver.df=1", "--max-memory", "1K", "-o",
                        str(tmp_path / "no.csv")], env=env,
                       capture_output=True, text=True)
    got = re.search(r"needs about ([0-9.e+]+) GB", r.stderr)
    assert r.returncode == 1 and got, r.stderr
    close("CLI's estimate (3 digits)", float(got.group(1)) * 1e9,
          m1["bytes"], 5e-3)
    with pytest.raises(slabtrack.Error):
        c.moving_memory(df=0.0)


def test_study(tmp_path):
    """Two designs: against the CLI's study (the binding), and the impact
    power against a second path, the trapezoidal integral of Case.power's
    PSD for each design (the study integrates inside the library)."""
    grid = {"solver.fmin": "10Hz", "solver.fmax": "300Hz", "solver.df": "5Hz"}
    c = slabtrack.load(REF)
    for k, v in grid.items():
        c.set(k, v)
    ks = [50e6, 200e6]
    got = c.study(["isolating_layer.k"], [[k] for k in ks], threads=2)
    sets = []
    for k, v in grid.items():
        sets += ["--set", "%s=%s" % (k, v)]
    want = cli_csv(tmp_path, "study", REF, "--grid",
                   "isolating_layer.k=50MPa/m:200MPa/m:2", *sets)
    close("study isolating_layer.k", got["isolating_layer.k"],
          want["isolating_layer.k"], 1e-9)
    # CSV precision: %.9e, tl_db %.6f, p2_index %.4f, defl_rms_max_m %.6e
    for k, rtol, atol in (("p_impact_w", RT, 0), ("p_bed_w", RT, 0),
                          ("force_rms_n", RT, 0), ("tl_db", RT, 5e-7),
                          ("p2_index", RT, 5e-5),
                          ("defl_rms_max_m", 5e-7, 0)):
        close("study " + k, got[k], want[k], rtol, atol)
    for i, k in enumerate(ks):
        d = slabtrack.load(REF)
        for key, v in grid.items():
            d.set(key, v)
        d.set("isolating_layer.k", "%gPa/m" % k)
        p = d.power()
        pt = np.trapz(p["p_impact_w"], p["freq_hz"])
        close("study p_impact_w = trapz(power) (k = %g)" % k,
              got["p_impact_w"][i], pt, 1e-9)
    assert list(got["thirds_hz"][:3]) == [12.5, 16.0, 20.0]
    one = c.study(["isolating_layer.k"], [[k] for k in ks], threads=1)
    close("study on 1 thread = 2 threads", one["p_bed_w"], got["p_bed_w"], 0)


def test_time_domain():
    """The time-domain solver through the package, against identities of
    the record itself: the contact force is k_H times the compression
    (wheel minus rail minus roughness, positive while in contact), and on a
    smooth rail its mean is the static load P_0 (the dynamic part of a
    steady passage has no mean)."""
    rigid = slabtrack.load(REF.replace("crts3_geotextile", "rigid_support"),
                           sets=["vehicle.model=wheel"])
    r = rigid.time_domain(duration=0.2, rough_fmax=0.0)
    comp = r["wheel_u_m"] - r["rail_u_m"] - r["roughness_m"]
    close("time domain: force = k_H (w_wheel - w_rail - r)", r["force_n"],
          r["k_h_n_m"] * comp, 1e-9, 1e-9 * r["p0_n"])
    mean = float(np.mean(r["force_n"]))
    print("smooth rail, 0.2 s: mean force %.1f N, P_0 %.1f N" %
          (mean, r["p0_n"]))
    assert abs(mean / r["p0_n"] - 1) < 0.01
    with pytest.raises(TypeError):
        rigid.time_domain(no_such_option=1)


def test_force_default_grid_is_the_case_grid():
    c = slabtrack.load(REF, sets=["solver.fmin=5", "solver.fmax=50",
                                  "solver.df=5"])
    np.testing.assert_array_equal(c.force()["freq_hz"],
                                  np.arange(5.0, 51.0, 5.0))


def test_power(tmp_path):
    c = slabtrack.load(REF)
    got = c.power(F)
    want = cli_csv(tmp_path, "power", REF, *GRID)
    assert list(got) == list(want)
    for k in want:
        if k.endswith("_db"):
            close("power " + k, got[k], want[k], 0, 5.1e-5)
        elif k == "balance_rel":
            close("power " + k, got[k], want[k], 5e-3, 1e-300)
        else:
            close("power " + k, got[k], want[k], RT)


def test_modes(tmp_path):
    c = slabtrack.load(REF)
    got = c.modes(fmax=300.0)
    want = cli_csv(tmp_path, "modes", REF, "--fmax", 300)
    assert list(got) == list(want)
    assert got["label"].tolist() == want["label"].tolist()
    close("modes freq_hz", got["freq_hz"], want["freq_hz"], 0, 5.1e-5)
    for k in ("damping_ratio", "e_wheel", "e_rail", "e_bed"):
        close("modes " + k, got[k], want[k], 0, 5.1e-6)


def test_from_dict_overrides_equal_set():
    a = slabtrack.from_dict({"isolating_layer": {"k": "60MPa/m"}}, base=REF)
    b = slabtrack.load(REF).set("isolating_layer.k", "60MPa/m")
    assert a.get("isolating_layer.k") == 60e6
    np.testing.assert_array_equal(a.receptance(F[:5], force_at=3.115),
                                  b.receptance(F[:5], force_at=3.115))


def test_from_whole_dict_equals_file():
    ini = configparser.ConfigParser(inline_comment_prefixes=(";",))
    ini.read(REF)
    d = {s: dict(ini[s]) for s in ini.sections()}
    c = slabtrack.from_dict(d)
    c.set("isolating_layer.k", "100MPa/m")   # re-read from the dict's text
    want = slabtrack.load(REF, sets=["isolating_layer.k=100MPa/m"])
    np.testing.assert_array_equal(c.receptance(F[:5], force_at=3.115),
                                  want.receptance(F[:5], force_at=3.115))


def test_errors_carry_the_library_message(tmp_path):
    with pytest.raises(slabtrack.Error, match="nonexistent.ini: cannot open"):
        slabtrack.load(tmp_path / "nonexistent.ini")
    c = slabtrack.load(REF)
    with pytest.raises(slabtrack.Error) as e:
        c.set("isolating_layer.k", -3)
    print("message:", e.value)
    assert str(e.value) == ("--set isolating_layer.k=-3: value -3 is out of "
                            "range: must be > 0 Pa/m (key isolating_layer.k)")
    assert c.get("isolating_layer.k") == 900e6   # left as it was
    with pytest.raises(slabtrack.Error) as e:
        c.get("slab.no_such_key")
    print("message:", e.value)
    assert str(e.value) == ("slab.no_such_key: no such case key "
                            "(docs/CASE_FILES.md)")   # as a study's --grid
    with pytest.raises(slabtrack.Error, match="<dict>:"):
        slabtrack.from_dict({"rail": {"mass": "heavy"}})
    with pytest.raises(slabtrack.Error):
        c.receptance([-1.0], force_at=1.0)
