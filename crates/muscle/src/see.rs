//! Series elastic element: a quadratic spring beyond its slack length (van Soest &
//! Bobbert 1993).

/// SEE stiffness `kSEE = FMAX/(strain·LSLACK)²`, N/m², so that the SEE force equals FMAX
/// at `LSEE = LSLACK·(1 + strain)` (van Soest & Bobbert 1993).
#[inline]
pub fn see_stiffness(fmax_n: f64, strain_at_fmax: f64, lslack_m: f64) -> f64 {
    let d = strain_at_fmax * lslack_m;
    fmax_n / (d * d)
}

/// SEE force `F = kSEE·max(0, LSEE − LSLACK)²`, N (van Soest & Bobbert 1993).
#[inline]
pub fn see_force(k_see: f64, lslack_m: f64, lsee_m: f64) -> f64 {
    let x = stretch(lsee_m, lslack_m);
    k_see * x * x
}

/// dF/dLSEE of [`see_force`], N/m.
#[inline]
pub fn see_force_slope(k_see: f64, lslack_m: f64, lsee_m: f64) -> f64 {
    2.0 * k_see * stretch(lsee_m, lslack_m)
}

/// Elastic energy stored in the SEE, `kSEE·max(0, LSEE − LSLACK)³/3`, J (the integral of
/// [`see_force`]).
#[inline]
pub fn see_energy(k_see: f64, lslack_m: f64, lsee_m: f64) -> f64 {
    let x = stretch(lsee_m, lslack_m);
    k_see * x * x * x / 3.0
}

/// The SEE stretch beyond slack, `max(0, LSEE − LSLACK)`, m (NaN in gives 0, as
/// `f64::max` does; written as a comparison, which compiles to one instruction).
#[inline(always)]
fn stretch(lsee_m: f64, lslack_m: f64) -> f64 {
    let d = lsee_m - lslack_m;
    if d > 0.0 {
        d
    } else {
        0.0
    }
}
