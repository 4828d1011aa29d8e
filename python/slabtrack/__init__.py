"""slabtrack: frequency-domain dynamics of ballastless (slab) railway track,
from Python.  ctypes over libslabtrack.so; numpy arrays in and out; SI units
(docs/MODEL.md); library errors raised as slabtrack.Error.

    c = slabtrack.load("case.ini")
    c.set("isolating_layer.k", "60MPa/m")
    alpha = c.receptance(f, force_at=3.115, response_at=3.115)   # m/N
    c.force(f), c.power(f), c.modes()   # dicts named as the CSV columns
"""
import ctypes
import ctypes.util
import os
import tempfile

import numpy as np

from . import _lib
from ._lib import Error, lib

__all__ = ["Case", "Error", "load", "from_dict", "version",
           "set_blas_threads"]


def version():
    """The version of the libslabtrack loaded ("major.minor.patch")."""
    return lib.st_version().decode()


def set_blas_threads(n):
    """Threads of OpenBLAS (a process-wide setting).  The library's own
    loops are OpenMP (OMP_NUM_THREADS); its matrices are small, so the CLI
    runs BLAS on one thread, and so does this package unless told."""
    try:
        blas = ctypes.CDLL(ctypes.util.find_library("openblas")
                           or "libopenblas.so.0")
        blas.openblas_set_num_threads(ctypes.c_int(int(n)))
    except (OSError, AttributeError):
        pass


set_blas_threads(1)


def _check(rc, err):
    if rc != 0:
        raise Error(err.code, err.msg.decode(errors="replace"))


def _dptr(a):
    return a.ctypes.data_as(_lib.c_double_p)


def _freqs(f):
    f = np.ascontiguousarray(np.atleast_1d(np.asarray(f, dtype=float)))
    if f.ndim != 1 or f.size == 0:
        raise ValueError("frequencies: a non-empty 1-D array (Hz)")
    return f


def _rail(side):
    if side in (0, "left"):
        return 0
    if side in (1, "right"):
        return 1
    raise ValueError("rail %r: 'left' or 'right'" % (side,))


class _Owned:
    """A library object freed by its X_free when the block ends."""

    def __init__(self, free):
        self.ptr = ctypes.c_void_p()
        self._free = free

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.ptr:
            self._free(self.ptr)
            self.ptr = ctypes.c_void_p()


class Case:
    """A case: the case file (or dict) with its overrides, as
    `slabtrack COMMAND CASE --set ...` reads it.  Every call computes from
    the case as it is now; set() changes it."""

    def __init__(self, path, sets=(), text=None, directory=None):
        self.path = os.fspath(path) if path is not None else None
        self.sets = [str(s) for s in sets]
        self._text = text          # a case built from a dict: its INI text
        self._dir = directory
        self._buf = ctypes.create_string_buffer(_lib.CASE_SIZE)
        self._reload()

    def _load(self, path):
        err = _lib.StError()
        arr = (ctypes.c_char_p * max(len(self.sets), 1))(
            *[s.encode() for s in self.sets])
        rc = lib.st_case_load(path.encode(), arr, len(self.sets), self._buf,
                              ctypes.byref(err))
        if rc != 0 and self._text is not None:
            msg = err.msg.decode(errors="replace").replace(path, "<dict>")
            raise Error(err.code, msg)
        _check(rc, err)

    def _reload(self):
        if self._text is None:
            return self._load(self.path)
        # relative paths in the dict resolve from self._dir
        fd, path = tempfile.mkstemp(prefix="slabtrack-case-", suffix=".ini",
                                    dir=self._dir or os.getcwd())
        try:
            with os.fdopen(fd, "w") as fp:
                fp.write(self._text)
            self._load(path)
        finally:
            os.unlink(path)

    @property
    def _ptr(self):
        return ctypes.cast(self._buf, ctypes.c_void_p)

    @property
    def name(self):
        return self._buf.raw[:128].split(b"\0", 1)[0].decode()

    def set(self, key, value):
        """Override one key, as --set key=value: value a number (SI) or
        text with a unit suffix ("60MPa/m").  The case is re-read and
        validated; on an error it is left as it was.  Returns self."""
        if isinstance(value, bool):
            value = int(value)
        self.sets.append("%s=%s" % (key, repr(value)
                                    if isinstance(value, float) else value))
        try:
            self._reload()
        except Error:
            self.sets.pop()
            self._reload()
            raise
        return self

    def get(self, key):
        """The value of a key: a float (SI) for numbers, a str for text and
        named choices."""
        err = _lib.StError()
        buf = ctypes.create_string_buffer(1024)
        _check(lib.st_case_get_text(self._ptr, key.encode(), buf, len(buf),
                                    ctypes.byref(err)), err)
        text = buf.value.decode()
        try:
            return float(text)
        except ValueError:
            return text

    def period(self):
        """L_u = slab.length + slab.gap (m)."""
        return lib.st_case_period(self._ptr)

    def freqs(self):
        """The case's frequency grid ([solver] fmin, fmax, df or points)."""
        err = _lib.StError()
        p = _lib.c_double_p()
        n = ctypes.c_size_t()
        _check(lib.st_case_freq_grid(self._ptr, ctypes.byref(p),
                                      ctypes.byref(n), ctypes.byref(err)),
               err)
        try:
            return np.ctypeslib.as_array(p, (n.value,)).copy()
        finally:
            ctypes.CDLL(None).free(p)

    def _track(self):
        t = _Owned(lib.st_track_free)
        err = _lib.StError()
        _check(lib.st_track_alloc(self._ptr, ctypes.byref(t.ptr),
                                  ctypes.byref(err)), err)
        return t

    # ------------------------------------------------------ receptance
    def receptance(self, freqs_hz, force_at, response_at=None,
                   loading="symmetric", rail="left", response_rail=None):
        """Rail receptance (m/N, complex, e^{+iωt}) of the infinite periodic
        track at freqs_hz: deflection at response_at per unit force at
        force_at (m from a slab start), as `slabtrack receptance`.
        Symmetric loading: a unit force on each rail; single: on `rail`,
        response on `response_rail` (default the same)."""
        f = _freqs(freqs_hz)
        lo = {"symmetric": _lib.ST_LOAD_SYMMETRIC,
              "single": _lib.ST_LOAD_SINGLE}.get(loading)
        if lo is None:
            raise ValueError("loading %r: 'symmetric' or 'single'" % loading)
        rf = _rail(rail)
        rr = rf if response_rail is None else _rail(response_rail)
        pf = _lib.StPoint(float(force_at), rf)
        pr = _lib.StPoint(float(force_at if response_at is None
                                else response_at), rr)
        out = np.empty(f.size, dtype=complex)
        err = _lib.StError()
        with self._track() as t:
            ws = _Owned(lib.st_rec_ws_free)
            with ws:
                ws.ptr = ctypes.c_void_p(lib.st_rec_ws_alloc(t.ptr, 1))
                if not ws.ptr:
                    raise MemoryError("slabtrack: receptance workspace")
                a = np.empty(1, dtype=complex)
                for i, fi in enumerate(f):
                    _check(lib.st_receptance_eval(
                        t.ptr, fi, lo, ctypes.byref(pf), 1, ctypes.byref(pr),
                        1, ws.ptr, _dptr(a), ctypes.byref(err)), err)
                    out[i] = a[0]
        return out

    # ----------------------------------------------------------- force
    def force(self, freqs_hz=None):
        """Stationary wheel–rail force of every wheel (`slabtrack force`):
        {"freq_hz", "w<j>_re", "w<j>_im" (N/m per unit roughness),
        "w<j>_psd" (N²/Hz under the case's roughness)}, j = 1..n_wheels.
        freqs_hz: default the case's grid."""
        f = self.freqs() if freqs_hz is None else _freqs(freqs_hz)
        err = _lib.StError()
        with self._track() as t, _Owned(lib.st_force_ws_free) as ws, \
                _Owned(lib.st_roughness_free) as rough:
            ws.ptr = ctypes.c_void_p(lib.st_force_ws_alloc(t.ptr,
                                                           ctypes.byref(err)))
            if not ws.ptr:
                _check(err.code or 2, err)
            nw = lib.st_force_n_wheels(ws.ptr)
            _check(lib.st_roughness_alloc(self._ptr, ctypes.byref(rough.ptr),
                                          ctypes.byref(err)), err)
            # one library call, the frequencies on the library's threads
            F = np.empty((f.size, nw), dtype=complex)
            sr = np.empty(f.size)
            _check(lib.st_force_spectrum(t.ptr, rough.ptr, _dptr(f), f.size,
                                         0, _dptr(F), _dptr(sr), None,
                                         ctypes.byref(err)), err)
        out = {"freq_hz": f}
        for j in range(nw):
            out["w%d_re" % (j + 1)] = F[:, j].real.copy()
            out["w%d_im" % (j + 1)] = F[:, j].imag.copy()
            out["w%d_psd" % (j + 1)] = (np.abs(F[:, j]) ** 2) * sr
        return out

    def force_moving(self, freqs_hz=None, power=True):
        """Moving formulation of the whole train (`slabtrack force
        --formulation moving`): the Hill system over the slab-passing
        harmonics with the moving-load Green's function (the case's
        solver.harmonics, solver.kappa_max, solver.doppler).  Returns
        {"freq_hz" (the moving grid (k + 1/2) δ inside the band),
        "w<j>_re", "w<j>_im" (N/m per unit roughness at Ω_k), "w<j>_psd"
        (N²/Hz, every sideband), and with power (needs solver.doppler =
        exact) "p_impact_psd_w_hz", "p_bed_psd_w_hz" (W/Hz, one rail side),
        "parametric": {"f_l_hz", "lines_n" (2|F_n| of each wheel, N, n =
        1..N, an N × n_wheels array)}}.  freqs_hz: a grid whose first, last
        and mean spacing give fmin, fmax, df (default the case's grid)."""
        f = self.freqs() if freqs_hz is None else _freqs(freqs_hz)
        opts = _lib.opts(lib, _lib.StMovingSpectraOpts)
        opts.power = 1 if power else 0
        opts.parametric = 1
        err = _lib.StError()
        sp = ctypes.POINTER(_lib.StMovingSpectra)()
        _check(lib.st_moving_spectra_compute(self._ptr, _dptr(f), f.size,
                                             ctypes.byref(opts),
                                             ctypes.byref(sp),
                                             ctypes.byref(err)), err)
        try:
            s = sp.contents
            nf, nw = s.nf, s.nw

            def arr(p, n=nf):
                return np.ctypeslib.as_array(p, (n,)).copy()

            F = arr(s.F, 2 * nf * nw).view(complex).reshape(nf, nw)
            psd = arr(s.fpsd, nf * nw).reshape(nf, nw)
            out = {"freq_hz": arr(s.f)}
            for j in range(nw):
                out["w%d_re" % (j + 1)] = F[:, j].real.copy()
                out["w%d_im" % (j + 1)] = F[:, j].imag.copy()
                out["w%d_psd" % (j + 1)] = psd[:, j].copy()
            if s.pt and s.bed:
                out["p_impact_psd_w_hz"] = arr(s.pt)
                out["p_bed_psd_w_hz"] = arr(s.bed)
            if s.par and s.par_harmonics > 0:
                N = s.par_harmonics
                par = arr(s.par, 2 * (2 * N + 1) * nw).view(complex)
                par = par.reshape(2 * N + 1, nw)
                out["parametric"] = {"f_l_hz": s.fL,
                                     "lines_n": 2.0 * np.abs(par[N + 1:])}
            return out
        finally:
            lib.st_moving_spectra_free(sp)

    def moving_memory(self, fmax=None, df=None, parametric=True, threads=1):
        """The peak memory of a moving-formulation run up to fmax (Hz) on
        a grid of step df (default the case's solver.fmax and solver.df)
        on `threads` OpenMP threads, with the parametric lines if
        parametric (st_moving_memory_estimate, docs/MOVING.md "Memory":
        within 0.8-1.25x of the measured peak RSS; it builds the track to
        size the Doppler rings).  Returns {"bytes" (the estimate),
        "lattice", "doppler", "hill", "parametric" (its parts, bytes: the
        lattice plus the largest of the other three, plus a fixed part),
        "frequencies", "harmonics", "par_harmonics", "ring", "par_ring"
        (units), "threads", "key" (the case key that shrinks the largest
        part)}."""
        fmax = self.get("solver.fmax") if fmax is None else float(fmax)
        df = self.get("solver.df") if df is None else float(df)
        m = _lib.StMovingMemory()
        err = _lib.StError()
        _check(lib.st_moving_memory_estimate(self._ptr, fmax, df,
                                             1 if parametric else 0,
                                             int(threads), ctypes.byref(m),
                                             ctypes.byref(err)), err)
        out = {k: getattr(m, k) for k in ("bytes", "lattice", "doppler",
                                          "hill", "parametric",
                                          "frequencies", "harmonics",
                                          "par_harmonics", "ring",
                                          "par_ring", "threads")}
        out["key"] = m.key.decode() if m.key else ""
        return out

    # ----------------------------------------------------------- power
    def power(self, freqs_hz=None, near=None, threads=0):
        """Stationary power flow (`slabtrack power`), PSDs in W/Hz per rail
        side: {"freq_hz", "p_impact_w", "p_bed_w", "vl_impact_db",
        "vl_bed_db", "tl_db", "p_rail_w", "p_fastener_w", "p_bed_near_w",
        "balance_rel", "w<j>_p_impact_w"}.  near: P_s near the wheels
        counts the fasteners within this distance (m; default one slab
        period).  threads: OpenMP threads over the frequencies (0: the
        OpenMP default); results do not depend on it."""
        f = self.freqs() if freqs_hz is None else _freqs(freqs_hz)
        opts = _lib.opts(lib, _lib.StPowerOpts)
        opts.near_dist = self.period() if near is None else float(near)
        opts.n_threads = int(threads)
        err = _lib.StError()
        sp = ctypes.POINTER(_lib.StPowerSpectra)()
        with self._track() as t, _Owned(lib.st_roughness_free) as rough:
            _check(lib.st_roughness_alloc(self._ptr, ctypes.byref(rough.ptr),
                                          ctypes.byref(err)), err)
            _check(lib.st_power_spectra_compute(
                t.ptr, rough.ptr, _dptr(f), f.size, ctypes.byref(opts),
                ctypes.byref(sp), ctypes.byref(err)), err)
        try:
            s = sp.contents
            nf, nw = s.nf, s.nw

            def arr(p, n=nf):
                return np.ctypeslib.as_array(p, (n,)).copy()

            pt, ps = arr(s.pt), arr(s.bed)
            rail, fast = arr(s.rail), arr(s.fastener)
            with np.errstate(divide="ignore", invalid="ignore"):
                bal = np.where(pt > 0, (pt - rail - fast - ps) / pt, 0.0)
            out = {"freq_hz": arr(s.f), "p_impact_w": pt, "p_bed_w": ps,
                   "vl_impact_db": np.array([lib.st_power_level_db(v)
                                             for v in pt]),
                   "vl_bed_db": np.array([lib.st_power_level_db(v)
                                          for v in ps]),
                   "tl_db": np.array([lib.st_power_tl_db(a, b)
                                      for a, b in zip(pt, ps)]),
                   "p_rail_w": rail, "p_fastener_w": fast,
                   "p_bed_near_w": arr(s.bed_near), "balance_rel": bal}
            ptw = arr(s.pt_wheel, nf * nw).reshape(nf, nw)
            for j in range(nw):
                out["w%d_p_impact_w" % (j + 1)] = ptw[:, j].copy()
            return out
        finally:
            lib.st_power_spectra_free(sp)

    # ----------------------------------------------------- time domain
    def time_domain(self, **opts):
        """The independent time-domain solver (docs/TIMEDOMAIN.md): the
        case's wheel or train over a sliding window of the track (the
        arrays are those of the leading wheel), Newmark average
        acceleration.  opts override st_td_opts_init's: dt, n_el, n_units,
        end_units, end_alpha, run_in, duration, f_ref, rough_fmin,
        rough_fmax (<= 0: smooth rail), seed, dynamic_only.  Returns
        {"t_s", "force_n" (total contact force), "rail_u_m", "wheel_u_m",
        "bed_u_m", "roughness_m", "rail_v_ms", "p0_n", "k_h_n_m",
        "bed_freq_hz", "bed_psd_w_hz"}.  The case must suit it
        (massless pads, ...): the library's message says what is
        missing."""
        o = _lib.opts(lib, _lib.StTdOpts)
        names = [n for n, _ in _lib.StTdOpts._fields_]
        for k, v in opts.items():
            if k not in names:
                raise TypeError("time_domain: unknown option %r (one of %s)"
                                % (k, ", ".join(names)))
            setattr(o, k, v)
        err = _lib.StError()
        rp = ctypes.POINTER(_lib.StTdResult)()
        _check(lib.st_td_run(self._ptr, ctypes.byref(o), ctypes.byref(rp),
                             ctypes.byref(err)), err)
        try:
            r = rp.contents

            def arr(p, n=r.n):
                return np.ctypeslib.as_array(p, (n,)).copy() if n else \
                    np.empty(0)

            return {"t_s": np.arange(r.n) * r.dt, "force_n": arr(r.force),
                    "rail_u_m": arr(r.rail_u), "wheel_u_m": arr(r.wheel_u),
                    "bed_u_m": arr(r.bed_u), "roughness_m": arr(r.roughness),
                    "rail_v_ms": arr(r.rail_v), "p0_n": r.p0,
                    "k_h_n_m": r.k_h, "bed_freq_hz": arr(r.bed_f, r.n_bed),
                    "bed_psd_w_hz": arr(r.bed_psd, r.n_bed)}
        finally:
            lib.st_td_result_free(rp)

    # ----------------------------------------------------------- study
    def study(self, keys, values, formulation="stationary", modes=True,
              near=None, threads=0):
        """A design study (`slabtrack study`, docs/STUDY.md) over the
        case's frequency grid: keys, a list of "section.key" names; values,
        one row per design (SI values, n_designs × len(keys)).  Returns
        {"<section.key>" (the designs' values), "force_rms_n", "p_impact_w",
        "p_bed_w", "tl_db", "force_rms_max_n", "p_bed_near_w", "p_rail_w",
        "p_fastener_w", "peak_impact_hz", "peak_bed_hz", "force_peak_hz",
        "balance_rel", "defl_rms_max_m", "p2_index", "p2_freqs_hz" (a list
        per design), "thirds_hz" (nominal band centres), "third_force_n2",
        "third_p_impact_w", "third_p_bed_w" (n_designs × bands)}, totals
        per rail side over the grid.  formulation: "stationary" or "moving"
        (the moving-load Green's function); modes: the P2 family and the
        intermodulation index from the coupled modes; threads: designs in
        parallel (0: the OpenMP default); results do not depend on it."""
        keys = [str(k) for k in keys]
        v = np.ascontiguousarray(np.asarray(values, dtype=float).reshape(
            -1, len(keys)))
        form = {"stationary": _lib.ST_STUDY_STATIONARY,
                "moving": _lib.ST_STUDY_MOVING}.get(formulation)
        if form is None:
            raise ValueError("formulation %r: 'stationary' or 'moving'"
                             % formulation)
        opts = _lib.opts(lib, _lib.StStudyOpts)
        opts.formulation = form
        opts.near_dist = self.period() if near is None else float(near)
        opts.modes = 1 if modes else 0
        opts.n_threads = int(threads)
        ckeys = (ctypes.c_char_p * len(keys))(*[k.encode() for k in keys])
        err = _lib.StError()
        nd = v.shape[0]
        rows = [None] * nd

        def keep(i, m, ctx):  # called once per design, possibly from
            rows[i] = _metrics_copy(m.contents)  # another thread
            return 0

        cb = _lib.STUDY_CB(keep)
        with _Owned(lib.st_study_free) as st:
            _check(lib.st_study_alloc(self._ptr, ckeys, len(keys),
                                      ctypes.byref(opts), ctypes.byref(st.ptr),
                                      ctypes.byref(err)), err)
            nb = lib.st_study_n_thirds(st.ptr)
            k = ctypes.c_int()
            thirds = np.empty(nb)
            for b in range(nb):
                lib.st_study_third_centre(st.ptr, b, ctypes.byref(k))
                thirds[b] = lib.st_third_octave_nominal(k.value)
            _check(lib.st_study_run(st.ptr, _dptr(v), nd, None, cb, None,
                                    ctypes.byref(err)), err)
        out = {key: v[:, j].copy() for j, key in enumerate(keys)}
        names = {"force_rms": "force_rms_n", "pt": "p_impact_w",
                 "bed": "p_bed_w", "tl_db": "tl_db",
                 "force_rms_max": "force_rms_max_n",
                 "bed_near": "p_bed_near_w", "rail": "p_rail_w",
                 "fastener": "p_fastener_w", "peak_pt_hz": "peak_impact_hz",
                 "peak_bed_hz": "peak_bed_hz", "fpeak_hz": "force_peak_hz",
                 "balance": "balance_rel", "defl_rms_max": "defl_rms_max_m",
                 "p2_index": "p2_index"}
        for c_name, py_name in names.items():
            out[py_name] = np.array([r[c_name] for r in rows])
        out["p2_freqs_hz"] = [r["p2_hz"] for r in rows]
        out["thirds_hz"] = thirds
        for c_name, py_name in (("third_force", "third_force_n2"),
                                ("third_pt", "third_p_impact_w"),
                                ("third_bed", "third_p_bed_w")):
            out[py_name] = np.array([r[c_name][:nb] for r in rows]).reshape(
                nd, nb)
        return out

    # ----------------------------------------------------------- modes
    def modes(self, n=None, fmax=None, units=None, elements_per_span=None,
              undamped=False):
        """Coupled modes of the finite wheel–rail–track-bed model
        (`slabtrack modes`): {"mode", "freq_hz", "damping_ratio", "e_wheel",
        "e_rail", "e_bed", "label"}; up to fmax (default solver.fmax), the
        first n (default all), units slab units (default solver.n_units),
        rail elements per fastener span (default 6); undamped: the undamped
        modes."""
        err = _lib.StError()
        co = _lib.opts(lib, _lib.StCmOpts)   # n_units 0: the case's
        if units is not None:
            co.n_units = int(units)
            if co.n_units < 1:
                raise ValueError("units: >= 1")
        if elements_per_span is not None:
            co.elems_per_span = int(elements_per_span)
            if co.elems_per_span < 1:
                raise ValueError("elements_per_span: >= 1")
        mo = _lib.opts(lib, _lib.StModesOpts)
        mo.f_max = self.get("solver.fmax") if fmax is None else float(fmax)
        if undamped:
            mo.damped = 0
        sm = ctypes.POINTER(_lib.StModes)()
        with _Owned(lib.st_bed_modes_free) as bed, \
                _Owned(lib.st_cmodel_free) as cm:
            _check(lib.st_bed_modes_for_case(self._ptr, 1,
                                             ctypes.byref(bed.ptr),
                                             ctypes.byref(err)), err)
            _check(lib.st_cmodel_alloc(self._ptr, bed.ptr, ctypes.byref(co),
                                       ctypes.byref(cm.ptr),
                                       ctypes.byref(err)), err)
            _check(lib.st_modes_solve(cm.ptr, ctypes.byref(mo),
                                      ctypes.byref(sm), ctypes.byref(err)),
                   err)
        try:
            s = sm.contents
            k = s.n_modes if n is None else min(int(n), s.n_modes)

            def arr(p):
                return np.ctypeslib.as_array(p, (s.n_modes,))[:k].copy()

            return {"mode": np.arange(1, k + 1),
                    "freq_hz": arr(s.freq_hz),
                    "damping_ratio": arr(s.damping_ratio),
                    "e_wheel": arr(s.e_wheel), "e_rail": arr(s.e_rail),
                    "e_bed": arr(s.e_bed),
                    "label": np.array([s.label[i].value.decode()
                                       for i in range(k)])}
        finally:
            lib.st_modes_free(sm)


def _metrics_copy(m):
    """A design's metrics as plain Python values (the struct is the
    library's, valid only during the callback)."""
    d = {n: getattr(m, n) for n, _ in _lib.StDesignMetrics._fields_
         if n not in ("p2_hz", "third_force", "third_pt", "third_bed",
                      "user_pt", "user_bed", "n_p2")}
    d["p2_hz"] = list(m.p2_hz[:m.n_p2])
    for n in ("third_force", "third_pt", "third_bed"):
        d[n] = np.array(getattr(m, n)[:])
    return d


def load(path, sets=()):
    """Read a case file (INI, docs/CASE_FILES.md) with optional overrides
    ["section.key=value", ...]; errors raise slabtrack.Error with the
    library's "file:line: what is wrong"."""
    return Case(path, sets)


def from_dict(d, base=None, directory=None):
    """A case from a dict.  With base (a case file): d holds overrides,
    {"section": {"key": value}} or {"section.key": value}.  Without: d is
    the whole case {"section": {"key": value, ...}, ...}, written as an
    INI file in `directory` (default the current one: relative paths in
    it resolve from there) and read back at every set(); messages name
    it "<dict>"."""
    if base is not None:
        sets = []
        for k, v in d.items():
            if isinstance(v, dict):
                sets += ["%s.%s=%s" % (k, kk, vv) for kk, vv in v.items()]
            else:
                sets.append("%s=%s" % (k, v))
        return Case(base, sets)
    lines = []
    for sec, keys in d.items():
        if not isinstance(keys, dict):
            raise ValueError("from_dict: %r: a whole case maps sections to "
                             "dicts of keys" % (sec,))
        lines.append("[%s]" % sec)
        lines += ["%s = %s" % (k, v) for k, v in keys.items()]
    return Case(None, text="\n".join(lines) + "\n", directory=directory)
