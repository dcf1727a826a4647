"""The C ABI from Python through ctypes (run by tests/python_ctypes.rs).

    python3 smoke.py /path/to/libmetab_energy_capi.so

Declares the header's structs and functions with ctypes, calls them, checks what the
header documents, and prints a JSON object of results that the Rust test compares with
the energy crate. Exits non-zero on a failed check.
"""

import ctypes as C
import json
import math
import sys


class MetabOptions(C.Structure):
    _fields_ = [
        ("model", C.c_int32),
        ("heat_floor", C.c_int32),
        ("slow_twitch_cap", C.c_int32),
        ("aerobic_factor", C.c_double),
        ("heat_floor_w_per_kg", C.c_double),
        ("vmax_ft", C.c_double),
        ("ft_st_vmax_ratio", C.c_double),
        ("smooth_b", C.c_double),
        ("smooth_epsilon", C.c_double),
    ]


class MetabMuscle(C.Structure):
    _fields_ = [("ft_percent", C.c_double), ("mass_kg", C.c_double), ("fmax_n", C.c_double)]


class MetabMuscleState(C.Structure):
    _fields_ = [
        ("stim", C.c_double),
        ("act", C.c_double),
        ("lce_m", C.c_double),
        ("lce_opt_m", C.c_double),
        ("vce_m_per_s", C.c_double),
        ("fce_n", C.c_double),
        ("fiso", C.c_double),
        ("fpe_n", C.c_double),
    ]


class MetabRates(C.Structure):
    _fields_ = [
        ("activation_heat", C.c_double),
        ("maintenance_heat", C.c_double),
        ("sl_heat", C.c_double),
        ("work_rate", C.c_double),
        ("total", C.c_double),
    ]


METAB_OK = 0
METAB_ERROR_NULL_POINTER = 1
METAB_ERROR_INVALID_ARGUMENT = 2
METAB_ERROR_LENGTH_MISMATCH = 3
METAB_MODEL_UCHIDA16 = 2
METAB_MODEL_BHARGAVA04 = 3


def load(path):
    lib = C.CDLL(path)
    lib.metab_options_default.argtypes = [C.POINTER(MetabOptions)]
    lib.metab_options_default.restype = C.c_int32
    lib.metab_energy_rates.argtypes = [C.POINTER(MetabOptions)] + [C.c_double] * 10 + [
        C.POINTER(MetabRates)
    ]
    lib.metab_energy_rates.restype = C.c_int32
    lib.metab_model_new.argtypes = [C.POINTER(MetabOptions), C.POINTER(MetabMuscle), C.c_size_t]
    lib.metab_model_new.restype = C.c_void_p
    lib.metab_model_len.argtypes = [C.c_void_p]
    lib.metab_model_len.restype = C.c_size_t
    lib.metab_model_rates.argtypes = [
        C.c_void_p,
        C.POINTER(MetabMuscleState),
        C.c_size_t,
        C.POINTER(MetabRates),
    ]
    lib.metab_model_rates.restype = C.c_int32
    lib.metab_model_free.argtypes = [C.c_void_p]
    lib.metab_model_free.restype = None
    lib.metab_last_error.argtypes = []
    lib.metab_last_error.restype = C.c_char_p
    lib.metab_energy_version.restype = C.c_char_p
    return lib


def terms(r):
    return [r.activation_heat, r.maintenance_heat, r.sl_heat, r.work_rate, r.total]


def main():
    lib = load(sys.argv[1])
    failures = []

    def check(cond, what):
        if not cond:
            failures.append(what)

    out = {"version": lib.metab_energy_version().decode()}

    opts = MetabOptions()
    check(lib.metab_options_default(C.byref(opts)) == METAB_OK, "options_default")
    opts.aerobic_factor = 1.0
    r = MetabRates()
    status = lib.metab_energy_rates(
        C.byref(opts), 20, 0.2, 0, 1, 1, 0.055, 0.055, -0.66, 0, 1, C.byref(r)
    )
    check(status == METAB_OK, "single status")
    check(abs(r.activation_heat + r.maintenance_heat + r.sl_heat - 161.2) < 1e-9, "161.2")
    out["single_umb03"] = terms(r)

    # A compiled model of 4 muscles (UCHIDA16), evaluated over 50 steps.
    n = 4
    muscles = (MetabMuscle * n)(*[MetabMuscle(20 + 15 * i, 0.2 + 0.1 * i, 0) for i in range(n)])
    uchida = MetabOptions()
    lib.metab_options_default(C.byref(uchida))
    uchida.model = METAB_MODEL_UCHIDA16
    model = lib.metab_model_new(C.byref(uchida), muscles, n)
    check(model is not None, "model_new")
    check(lib.metab_model_len(model) == n, "model_len")
    states = (MetabMuscleState * n)()
    rates = (MetabRates * n)()
    steps = []
    for k in range(50):
        for i in range(n):
            phase = 0.1 * k + i
            states[i] = MetabMuscleState(
                0.5 + 0.5 * math.sin(phase),
                0.5 + 0.5 * math.sin(phase - 0.3),
                0.08 * (1 + 0.2 * math.cos(phase)),
                0.08,
                0.3 * math.sin(phase),
                1000 * (0.5 + 0.5 * math.sin(phase)),
                1.0,
                0.0,
            )
        check(lib.metab_model_rates(model, states, n, rates) == METAB_OK, "model_rates")
        if k % 10 == 0:
            steps.append(
                {
                    "states": [
                        [s.stim, s.act, s.lce_m, s.lce_opt_m, s.vce_m_per_s, s.fce_n, s.fiso]
                        for s in states
                    ],
                    "rates": [terms(x) for x in rates],
                }
            )
        for x in rates:
            check(x.total >= -1e-9, "uchida16 total >= 0")
    out["uchida16_steps"] = steps

    # Bad input: NaN in muscle 2's fibre force; a wrong length; NULL states.
    states[2].fce_n = float("nan")
    check(
        lib.metab_model_rates(model, states, n, rates) == METAB_ERROR_INVALID_ARGUMENT,
        "nan status",
    )
    out["error_nan"] = lib.metab_last_error().decode()
    check(
        lib.metab_model_rates(model, states, n - 1, rates) == METAB_ERROR_LENGTH_MISMATCH,
        "length status",
    )
    check(lib.metab_model_rates(model, None, n, rates) == METAB_ERROR_NULL_POINTER, "null")
    lib.metab_model_free(model)

    # BHARGAVA04 with a passive fibre force: alpha = 0.25 (FCE + FPE) while shortening.
    bhargava = MetabOptions()
    lib.metab_options_default(C.byref(bhargava))
    bhargava.model = METAB_MODEL_BHARGAVA04
    muscle = (MetabMuscle * 1)(MetabMuscle(35, 0.5, 0))
    model = lib.metab_model_new(C.byref(bhargava), muscle, 1)
    check(model is not None, "bhargava model_new")
    state = (MetabMuscleState * 1)(MetabMuscleState(0.9, 0.6, 0.104, 0.08, -0.3, 700, 0.8, 250))
    passive = (MetabRates * 1)()
    check(lib.metab_model_rates(model, state, 1, passive) == METAB_OK, "bhargava rates")
    check(abs(passive[0].sl_heat - 0.25 * 950 * 0.3 / 0.5) < 1e-9, "alpha of fce + fpe")
    out["bhargava04_passive"] = terms(passive[0])
    lib.metab_model_free(model)

    out["failures"] = failures
    print(json.dumps(out))
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
