//! CE force-length relation (van Soest & Bobbert 1993).

/// Normalised isometric CE force FISO at relative length `lrel = LCE/LCEOPT` and its
/// slope dFISO/dlrel: the parabola `1 − ((lrel − 1)/width)²` of van Soest & Bobbert
/// (1993), floored at `fiso_min` (Umberger's Fortran floors at 1e-5) so the
/// force-velocity relation stays defined outside `1 ± width` (slope 0 there).
/// Takes `inv_width = 1/width`.
#[inline]
pub fn fiso_and_slope(lrel: f64, inv_width: f64, fiso_min: f64) -> (f64, f64) {
    let x = (lrel - 1.0) * inv_width;
    let q = 1.0 - x * x;
    if q > fiso_min {
        (q, -2.0 * x * inv_width)
    } else {
        (fiso_min, 0.0)
    }
}

/// [`fiso_and_slope`] at CE length `lce` (m) of a muscle with `1/LCEOPT` =
/// `inv_lce_opt` (1/m): FISO and dFISO/dLCE (1/m).
#[inline(always)]
pub fn fiso_and_slope_at_length(
    lce: f64,
    inv_lce_opt: f64,
    inv_width: f64,
    fiso_min: f64,
) -> (f64, f64) {
    let (phi, slope) = fiso_and_slope(lce * inv_lce_opt, inv_width, fiso_min);
    (phi, slope * inv_lce_opt)
}

/// FISO of [`fiso_and_slope`] for a parabola half-width `width`.
#[inline]
pub fn fiso(lrel: f64, width: f64, fiso_min: f64) -> f64 {
    fiso_and_slope(lrel, 1.0 / width, fiso_min).0
}

/// dFISO/dlrel of [`fiso_and_slope`] for a parabola half-width `width`.
#[inline]
pub fn fiso_slope(lrel: f64, width: f64, fiso_min: f64) -> f64 {
    fiso_and_slope(lrel, 1.0 / width, fiso_min).1
}
