"""ctypes declarations of libslabtrack.so: the library, the public structs
the package reads (mirrors of include/*.h, checked against the library's
st_struct_size at import) and the prototypes of the functions it calls."""
import ctypes
import ctypes.util
import os

c_double_p = ctypes.POINTER(ctypes.c_double)


class Error(Exception):
    """An error reported by libslabtrack: .code (st_status) and the
    library's message (for input errors it starts with "file:line: ")."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code
        self.message = message


class StError(ctypes.Structure):
    _fields_ = [("code", ctypes.c_int), ("msg", ctypes.c_char * 1024),
                ("src_file", ctypes.c_char_p), ("src_line", ctypes.c_int)]


class StPoint(ctypes.Structure):
    _fields_ = [("x", ctypes.c_double), ("rail", ctypes.c_int)]


class StWheelInput(ctypes.Structure):
    _fields_ = [("rough", ctypes.c_void_p), ("speed", ctypes.c_double),
                ("filtered", ctypes.c_int), ("half_length", ctypes.c_double)]


class StPowerOpts(ctypes.Structure):
    _fields_ = [("near_dist", ctypes.c_double), ("n_threads", ctypes.c_int)]


class StPowerSpectra(ctypes.Structure):
    _fields_ = [("nf", ctypes.c_size_t), ("nw", ctypes.c_size_t),
                ("f", c_double_p), ("sr", c_double_p),
                ("F", c_double_p), ("u", c_double_p),  # double complex *
                ("pt_wheel", c_double_p), ("pt", c_double_p),
                ("rail", c_double_p), ("fastener", c_double_p),
                ("bed", c_double_p), ("bed_near", c_double_p),
                ("wheel_x", c_double_p), ("near_dist", ctypes.c_double),
                ("p0", ctypes.c_double), ("balance", ctypes.c_double),
                ("wheel_sum", ctypes.c_double)]


class StCmOpts(ctypes.Structure):
    _fields_ = [("n_units", ctypes.c_int), ("elems_per_span", ctypes.c_int),
                ("rail_clamped", ctypes.c_int), ("no_wheel", ctypes.c_int),
                ("free_ends", ctypes.c_int)]


class StModesOpts(ctypes.Structure):
    _fields_ = [("f_max", ctypes.c_double), ("cut_factor", ctypes.c_double),
                ("damped", ctypes.c_int),
                ("progress", ctypes.c_void_p),  # a C callback, unused here
                ("progress_ctx", ctypes.c_void_p)]


class StModes(ctypes.Structure):
    _fields_ = [("n_modes", ctypes.c_size_t), ("n_dof", ctypes.c_size_t),
                ("freq_hz", c_double_p), ("damping_ratio", c_double_p),
                ("e_wheel", c_double_p), ("e_rail", c_double_p),
                ("e_bed", c_double_p), ("shape", c_double_p),
                ("label", ctypes.POINTER(ctypes.c_char * 40)),
                ("n_basis", ctypes.c_size_t),
                ("n_overdamped", ctypes.c_size_t)]


class StMovingSpectraOpts(ctypes.Structure):
    _fields_ = [("power", ctypes.c_int), ("parametric", ctypes.c_int),
                ("rough", ctypes.c_void_p), ("bed", ctypes.c_void_p),
                ("progress", ctypes.c_void_p),  # a C callback, unused here
                ("progress_ctx", ctypes.c_void_p)]


class StMovingSpectra(ctypes.Structure):
    _fields_ = [("nf", ctypes.c_size_t), ("nw", ctypes.c_size_t),
                ("f", c_double_p), ("sr", c_double_p),
                ("F", c_double_p),  # double complex *
                ("fpsd", c_double_p), ("pt", c_double_p),
                ("pt_wheel", c_double_p), ("bed", c_double_p),
                ("wheel_x", c_double_p), ("p0", ctypes.c_double),
                ("fL", ctypes.c_double), ("harmonics", ctypes.c_int),
                ("par", c_double_p),  # double complex *
                ("defl_psd", c_double_p), ("par_harmonics", ctypes.c_int)]


ST_SWEEP_MAX_P2 = 8            # include/slabtrack_power.h
ST_STUDY_MAX_BANDS = 32        # include/slabtrack_study.h
ST_STUDY_MAX_THIRDS = 48
ST_STUDY_STATIONARY, ST_STUDY_MOVING = 0, 1


class StStudyOpts(ctypes.Structure):
    _fields_ = [("formulation", ctypes.c_int), ("near_dist", ctypes.c_double),
                ("modes", ctypes.c_int), ("modes_fmax", ctypes.c_double),
                ("bands", c_double_p), ("n_bands", ctypes.c_size_t),
                ("n_threads", ctypes.c_int)]


class StDesignMetrics(ctypes.Structure):
    _fields_ = [(n, ctypes.c_double) for n in (
        "force_rms", "force_rms_max", "pt", "bed", "bed_near", "rail",
        "fastener", "tl_db", "peak_pt_hz", "peak_bed_hz", "fpeak_hz",
        "balance", "defl_rms_max")] + [
        ("n_p2", ctypes.c_size_t),
        ("p2_hz", ctypes.c_double * ST_SWEEP_MAX_P2),
        ("p2_index", ctypes.c_double),
        ("third_force", ctypes.c_double * ST_STUDY_MAX_THIRDS),
        ("third_pt", ctypes.c_double * ST_STUDY_MAX_THIRDS),
        ("third_bed", ctypes.c_double * ST_STUDY_MAX_THIRDS),
        ("user_pt", ctypes.c_double * ST_STUDY_MAX_BANDS),
        ("user_bed", ctypes.c_double * ST_STUDY_MAX_BANDS)]


STUDY_CB = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_size_t,
                            ctypes.POINTER(StDesignMetrics), ctypes.c_void_p)


class StTdOpts(ctypes.Structure):
    _fields_ = [("dt", ctypes.c_double), ("n_el", ctypes.c_int),
                ("n_units", ctypes.c_int), ("end_units", ctypes.c_int),
                ("end_alpha", ctypes.c_double), ("run_in", ctypes.c_double),
                ("duration", ctypes.c_double), ("f_ref", ctypes.c_double),
                ("rough_fmin", ctypes.c_double),
                ("rough_fmax", ctypes.c_double),
                ("seed", ctypes.c_ulong), ("dynamic_only", ctypes.c_int),
                ("reference", ctypes.c_int), ("at", ctypes.c_void_p),
                ("n_at", ctypes.c_size_t), ("esd_fmax", ctypes.c_double),
                ("n_histories", ctypes.c_int)]


class StTdResult(ctypes.Structure):
    _fields_ = [("n", ctypes.c_size_t), ("dt", ctypes.c_double),
                ("force", c_double_p), ("rail_u", c_double_p),
                ("wheel_u", c_double_p), ("bed_u", c_double_p),
                ("roughness", c_double_p), ("rail_v", c_double_p),
                ("p0", ctypes.c_double), ("k_h", ctypes.c_double),
                ("n_dof", ctypes.c_size_t), ("kl", ctypes.c_size_t),
                ("seconds", ctypes.c_double), ("n_bed", ctypes.c_size_t),
                ("bed_units", ctypes.c_size_t), ("bed_f", c_double_p),
                ("bed_psd", c_double_p), ("n_wheels", ctypes.c_size_t),
                ("wheel_s", c_double_p), ("n_at", ctypes.c_size_t),
                ("n_pass", ctypes.c_size_t), ("n_esd", ctypes.c_size_t),
                ("esd_df", ctypes.c_double), ("esd", c_double_p),
                ("n_hist", ctypes.c_size_t), ("hist_cap", ctypes.c_size_t),
                ("hist_len", ctypes.c_void_p), ("hist_lead", ctypes.c_void_p),
                ("hist", c_double_p)]


class StMovingMemory(ctypes.Structure):
    _fields_ = [("bytes", ctypes.c_double), ("lattice", ctypes.c_double),
                ("doppler", ctypes.c_double), ("hill", ctypes.c_double),
                ("parametric", ctypes.c_double),
                ("frequencies", ctypes.c_size_t),
                ("harmonics", ctypes.c_int), ("par_harmonics", ctypes.c_int),
                ("ring", ctypes.c_int), ("par_ring", ctypes.c_int),
                ("threads", ctypes.c_int), ("key", ctypes.c_char_p)]


MIRRORS = {"st_error": StError, "st_point": StPoint,
           "st_wheel_input": StWheelInput, "st_power_opts": StPowerOpts,
           "st_power_spectra": StPowerSpectra, "st_cm_opts": StCmOpts,
           "st_modes_opts": StModesOpts, "st_modes": StModes,
           "st_moving_spectra_opts": StMovingSpectraOpts,
           "st_moving_spectra": StMovingSpectra,
           "st_study_opts": StStudyOpts,
           "st_design_metrics": StDesignMetrics,
           "st_td_opts": StTdOpts, "st_td_result": StTdResult,
           "st_moving_memory": StMovingMemory}

ST_LOAD_SYMMETRIC, ST_LOAD_SINGLE = 0, 1


def opts(lib, mirror):
    """An options struct set to the library's documented defaults by its
    st_X_opts_init (the defaults live in the library only)."""
    name = next(n for n, m in MIRRORS.items() if m is mirror)
    o = mirror()
    getattr(lib, name + "_init")(ctypes.byref(o))
    return o


# The library this package is written for: its soname by the 0.x rule
# (docs/LIBRARY.md: an incompatible change bumps MINOR before 1.0, and the
# soname is libslabtrack.so.0.MINOR).  _check_version refuses another.
API_VERSION = (0, 4)
SONAME = "libslabtrack.so.%d.%d" % API_VERSION


def _find():
    env = os.environ.get("SLABTRACK_LIBRARY")
    if env:
        return env
    here = os.path.dirname(os.path.abspath(__file__))
    tree = os.path.join(here, "..", "..", "build", SONAME)
    for name in (SONAME, ctypes.util.find_library("slabtrack")):
        if not name:
            continue
        try:
            ctypes.CDLL(name)
            return name
        except OSError:
            pass
    if os.path.exists(tree):
        return tree
    raise OSError("slabtrack: %s not found: install the library (make "
                  "install) or set SLABTRACK_LIBRARY" % SONAME)


def _declare(lib):
    P, I, D, S = ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_size_t
    E = ctypes.POINTER(StError)
    pp = ctypes.POINTER(ctypes.c_void_p)
    cs = ctypes.c_char_p
    protos = {
        "st_version": (cs, []),
        "st_version_number": (I, []),
        "st_struct_size": (S, [cs]),
        "st_case_load": (I, [cs, ctypes.POINTER(cs), S, P, E]),
        "st_case_get_number": (I, [P, cs, c_double_p, E]),
        "st_case_get_text": (I, [P, cs, ctypes.c_char_p, S, E]),
        "st_case_period": (D, [P]),
        "st_case_freq_grid": (I, [P, ctypes.POINTER(c_double_p),
                                   ctypes.POINTER(S), E]),
        "st_track_alloc": (I, [P, pp, E]),
        "st_track_free": (None, [P]),
        "st_rec_ws_alloc": (P, [P, S]),
        "st_rec_ws_free": (None, [P]),
        "st_receptance_eval": (I, [P, D, I, ctypes.POINTER(StPoint), S,
                                   ctypes.POINTER(StPoint), S, P, c_double_p,
                                   E]),
        "st_roughness_alloc": (I, [P, pp, E]),
        "st_roughness_free": (None, [P]),
        "st_force_ws_alloc": (P, [P, E]),
        "st_force_ws_free": (None, [P]),
        "st_force_n_wheels": (S, [P]),
        "st_force_static_load": (D, [P]),
        "st_force_stationary": (I, [P, P, D, c_double_p, c_double_p, E]),
        "st_force_spectrum": (I, [P, P, c_double_p, S, I, c_double_p,
                                  c_double_p, c_double_p, E]),
        "st_wheel_input_init": (I, [P, P, D, ctypes.POINTER(StWheelInput), E]),
        "st_wheel_input_psd": (D, [ctypes.POINTER(StWheelInput), D]),
        "st_power_spectra_compute": (I, [P, P, c_double_p, S,
                                         ctypes.POINTER(StPowerOpts),
                                         ctypes.POINTER(
                                             ctypes.POINTER(StPowerSpectra)),
                                         E]),
        "st_power_spectra_free": (None, [ctypes.POINTER(StPowerSpectra)]),
        "st_power_level_db": (D, [D]),
        "st_power_tl_db": (D, [D, D]),
        "st_bed_modes_for_case": (I, [P, I, pp, E]),
        "st_bed_modes_free": (None, [P]),
        "st_cm_opts_init": (None, [ctypes.POINTER(StCmOpts)]),
        "st_modes_opts_init": (None, [ctypes.POINTER(StModesOpts)]),
        "st_power_opts_init": (None, [ctypes.POINTER(StPowerOpts)]),
        "st_moving_spectra_opts_init": (
            None, [ctypes.POINTER(StMovingSpectraOpts)]),
        "st_study_opts_init": (None, [ctypes.POINTER(StStudyOpts)]),
        "st_td_opts_init": (None, [ctypes.POINTER(StTdOpts)]),
        "st_cmodel_alloc": (I, [P, P, ctypes.POINTER(StCmOpts), pp, E]),
        "st_cmodel_free": (None, [P]),
        "st_modes_solve": (I, [P, ctypes.POINTER(StModesOpts),
                               ctypes.POINTER(ctypes.POINTER(StModes)), E]),
        "st_modes_free": (None, [ctypes.POINTER(StModes)]),
        "st_moving_spectra_compute": (
            I, [P, c_double_p, S, ctypes.POINTER(StMovingSpectraOpts),
                ctypes.POINTER(ctypes.POINTER(StMovingSpectra)), E]),
        "st_moving_spectra_free": (None, [ctypes.POINTER(StMovingSpectra)]),
        "st_moving_memory_estimate": (I, [P, D, D, I, I,
                                          ctypes.POINTER(StMovingMemory), E]),
        "st_study_alloc": (I, [P, ctypes.POINTER(cs), S,
                               ctypes.POINTER(StStudyOpts), pp, E]),
        "st_study_free": (None, [P]),
        "st_study_run": (I, [P, c_double_p, S, P, STUDY_CB, P, E]),
        "st_study_n_thirds": (S, [P]),
        "st_study_third_centre": (D, [P, S, ctypes.POINTER(I)]),
        "st_third_octave_nominal": (D, [I]),
        "st_td_run": (I, [P, ctypes.POINTER(StTdOpts),
                          ctypes.POINTER(ctypes.POINTER(StTdResult)), E]),
        "st_td_result_free": (None, [ctypes.POINTER(StTdResult)]),
    }
    for name, (res, args) in protos.items():
        fn = getattr(lib, name)
        fn.restype = res
        fn.argtypes = args
    have = lib.st_version_number()
    if (have // 10000, have // 100 % 100) != API_VERSION:
        raise ImportError(
            "slabtrack: %s is libslabtrack %s, this package is written for "
            "%d.%d (the 0.x rule: another MINOR is incompatible)"
            % (PATH, lib.st_version().decode(), API_VERSION[0],
               API_VERSION[1]))
    for name, mirror in MIRRORS.items():
        want = lib.st_struct_size(name.encode())
        if want != ctypes.sizeof(mirror):
            raise ImportError(
                "slabtrack: the library's %s is %d bytes, the package's "
                "mirror %d: rebuild the package against this library's "
                "include/ (python/slabtrack/_lib.py)"
                % (name, want, ctypes.sizeof(mirror)))


def _quiet_gsl():
    """GSL's default error handler aborts the process; the library checks
    every GSL status itself (as the CLI does, src/cli/main.c), so the
    handler is switched off for the process that loads the package."""
    name = ctypes.util.find_library("gsl")
    try:
        gsl = ctypes.CDLL(name or "libgsl.so.27")
        gsl.gsl_set_error_handler_off.restype = ctypes.c_void_p
        gsl.gsl_set_error_handler_off()
    except (OSError, AttributeError):
        pass


PATH = _find()
lib = ctypes.CDLL(PATH)
_declare(lib)
_quiet_gsl()
CASE_SIZE = lib.st_struct_size(b"st_case")
