//! Hostile inputs through the exported functions, called from Rust as C calls them
//! (issue #17): every rate returned with `METAB_OK` is finite, else the call is an error
//! naming the input; counts that cannot be arrays are refused.

use std::ffi::CStr;

use metab_energy_capi::{
    metab_energy_rates, metab_last_error, metab_model_free, metab_model_new, metab_model_rates,
    metab_options_default, MetabMuscle, MetabMuscleState, MetabOptions, MetabRates,
    METAB_ERROR_INVALID_ARGUMENT, METAB_OK,
};

fn last_error() -> String {
    // SAFETY: metab_last_error returns a NUL-terminated string valid until the next call
    // on this thread; it is copied at once.
    unsafe { CStr::from_ptr(metab_last_error()) }
        .to_string_lossy()
        .into_owned()
}

fn default_options() -> MetabOptions {
    let mut o = std::mem::MaybeUninit::<MetabOptions>::uninit();
    // SAFETY: o is writable for one MetabOptions.
    assert_eq!(unsafe { metab_options_default(o.as_mut_ptr()) }, METAB_OK);
    // SAFETY: metab_options_default returned METAB_OK, so it wrote *o.
    unsafe { o.assume_init() }
}

const ZERO: MetabRates = MetabRates {
    activation_heat: 0.0,
    maintenance_heat: 0.0,
    sl_heat: 0.0,
    work_rate: 0.0,
    total: 0.0,
};

/// `metab_energy_rates` for the soleus-like state of the issue with `vce`, `opts`, `mass`.
fn one(opts: &MetabOptions, mass: f64, vce: f64) -> (i32, MetabRates) {
    let mut out = ZERO;
    // SAFETY: opts and out are valid references for the call.
    let status = unsafe {
        metab_energy_rates(
            opts, 20.0, mass, 0.0, 1.0, 1.0, 0.055, 0.055, vce, 100.0, 1.0, &mut out,
        )
    };
    (status, out)
}

fn finite(r: &MetabRates) -> bool {
    [
        r.activation_heat,
        r.maintenance_heat,
        r.sl_heat,
        r.work_rate,
        r.total,
    ]
    .iter()
    .all(|x| x.is_finite())
}

#[test]
fn rates_that_would_overflow_are_errors_not_ok_with_nan() {
    let d = default_options();
    let (status, r) = one(&d, 0.2, -0.3);
    assert_eq!(status, METAB_OK);
    assert!(finite(&r));

    let (status, r) = one(&d, 0.2, 1e308);
    assert_eq!(status, METAB_ERROR_INVALID_ARGUMENT, "{r:?}");
    assert!(last_error().contains("vce_m_per_s"), "{}", last_error());

    let (status, _) = one(&d, 1e308, -0.3);
    assert_eq!(status, METAB_ERROR_INVALID_ARGUMENT);
    assert!(last_error().contains("mass_kg"), "{}", last_error());

    let huge_s = MetabOptions {
        aerobic_factor: 1e308,
        ..d
    };
    let (status, _) = one(&huge_s, 0.2, -0.3);
    assert_eq!(status, METAB_ERROR_INVALID_ARGUMENT);
    assert!(last_error().contains("aerobic_factor"), "{}", last_error());

    let tiny_b = MetabOptions {
        smooth_b: 1e-308,
        ..d
    };
    let (status, _) = one(&tiny_b, 0.2, -0.3);
    assert_eq!(status, METAB_ERROR_INVALID_ARGUMENT);
    assert!(last_error().contains("smoothing"), "{}", last_error());
}

#[test]
fn the_per_step_call_refuses_a_state_whose_rates_overflow() {
    let muscles = [MetabMuscle {
        ft_percent: 20.0,
        mass_kg: 0.2,
        fmax_n: 0.0,
    }];
    // SAFETY: NULL options (defaults); muscles points to 1 valid MetabMuscle.
    let model = unsafe { metab_model_new(std::ptr::null(), muscles.as_ptr(), 1) };
    assert!(!model.is_null(), "{}", last_error());
    let state = MetabMuscleState {
        stim: 1.0,
        act: 1.0,
        lce_m: 0.055,
        lce_opt_m: 0.055,
        vce_m_per_s: 1e308,
        fce_n: 100.0,
        fiso: 1.0,
        fpe_n: 0.0,
    };
    let mut out = [ZERO];
    // SAFETY: model is live; state and out hold 1 element each.
    let status = unsafe { metab_model_rates(model, &state, 1, out.as_mut_ptr()) };
    // SAFETY: model came from metab_model_new and is not used afterwards.
    unsafe { metab_model_free(model) };
    assert_eq!(status, METAB_ERROR_INVALID_ARGUMENT, "{:?}", out[0]);
    assert!(last_error().contains("muscle 0"), "{}", last_error());
    assert!(last_error().contains("vce_m_per_s"), "{}", last_error());
}

/// Issue #17, item 9: `metab_model_new(n = 2^62)` with a 3-element array returned a
/// 0-muscle model; a count no array can have is an error naming `n`.
#[test]
fn counts_no_array_can_have_are_refused() {
    let muscles = [MetabMuscle {
        ft_percent: 20.0,
        mass_kg: 0.2,
        fmax_n: 0.0,
    }; 3];
    for n in [1usize << 62, usize::MAX, (1 << 20) + 1] {
        // SAFETY: the count is refused before the array is read (that is the test); a
        // wrong implementation would read past the 3 elements.
        let model = unsafe { metab_model_new(std::ptr::null(), muscles.as_ptr(), n) };
        assert!(model.is_null(), "n = {n} gave a model");
        assert!(last_error().contains("`n`"), "{}", last_error());
        assert!(last_error().contains(&n.to_string()), "{}", last_error());
    }

    // SAFETY: as above; muscles holds 3 valid elements.
    let model = unsafe { metab_model_new(std::ptr::null(), muscles.as_ptr(), 3) };
    assert!(!model.is_null(), "{}", last_error());
    let states = [MetabMuscleState {
        stim: 0.5,
        act: 0.5,
        lce_m: 0.055,
        lce_opt_m: 0.055,
        vce_m_per_s: 0.0,
        fce_n: 10.0,
        fiso: 1.0,
        fpe_n: 0.0,
    }; 3];
    let mut out = [ZERO; 3];
    // SAFETY: model is live; the count is refused before states/out are touched.
    let status = unsafe { metab_model_rates(model, states.as_ptr(), 1 << 62, out.as_mut_ptr()) };
    assert_eq!(status, METAB_ERROR_INVALID_ARGUMENT, "{}", last_error());
    // SAFETY: model is live; states and out hold 3 elements each.
    let status = unsafe { metab_model_rates(model, states.as_ptr(), 3, out.as_mut_ptr()) };
    // SAFETY: model came from metab_model_new and is not used afterwards.
    unsafe { metab_model_free(model) };
    assert_eq!(status, METAB_OK, "{}", last_error());
    assert!(out.iter().all(finite));
}
