//! The UMB03 equations, one function each. All rates in W per kg of muscle.

use crate::options::SlowTwitchCap;

/// Combined activation + maintenance heat rate at full activation and optimal length,
/// `hAM = 1.28·%FT + 25` W/kg (UMB03 Eq. 8, after Bolstad & Ersland 1978).
#[inline]
pub fn h_am_max(ft_percent: f64) -> f64 {
    1.28 * ft_percent + 25.0
}

/// Fraction of `hAM` that is activation heat (UMB03: 40 %; the other 60 % is maintenance).
pub const ACTIVATION_SHARE: f64 = 0.4;

/// Slow-twitch shortening heat coefficient `αS_ST = 4·25/ṼMAX_ST`, W/kg per LCEOPT/s
/// (UMB03 Eq. 9).
#[inline]
pub fn alpha_s_st(vmax_st: f64) -> f64 {
    4.0 * 25.0 / vmax_st
}

/// Fast-twitch shortening heat coefficient `αS_FT = 1·153/ṼMAX_FT`, W/kg per LCEOPT/s
/// (UMB03 Eq. 10).
#[inline]
pub fn alpha_s_ft(vmax_ft: f64) -> f64 {
    153.0 / vmax_ft
}

/// Lengthening heat coefficient `αL = 4·αS_ST`, W/kg per LCEOPT/s (UMB03 Eq. 12).
#[inline]
pub fn alpha_l(alpha_s_st: f64) -> f64 {
    4.0 * alpha_s_st
}

/// Activation scaling `A = STIM` if STIM > ACT, else `(STIM + ACT)/2` (UMB03 Eq. 15):
/// heat rises with excitation and decays faster than the active state.
#[inline]
pub fn activation_scaling(stim: f64, act: f64) -> f64 {
    if stim > act {
        stim
    } else {
        0.5 * (stim + act)
    }
}

/// Activation-maintenance scaling `A_AM = A^0.6` (UMB03 Eq. 16). For `2^−15 ≤ A < 2`
/// by table and series (within 4 ulp of `powf`, relative error below 10⁻¹⁵), else
/// `powf`.
#[inline]
pub fn a_am(a: f64) -> f64 {
    crate::pow::pow_0_6(a)
}

/// [`a_am`] of `N` activation scalings at once (UMB03 Eq. 16), the same bits each.
#[inline]
pub fn a_am_lanes<const N: usize>(a: &[f64; N], out: &mut [f64; N]) {
    crate::pow::pow_0_6_lanes(a, out)
}

/// Shortening-heat scaling `A_S = A^2` (UMB03 Eq. 17).
#[inline]
pub fn a_s(a: f64) -> f64 {
    a * a
}

/// Activation and maintenance heat rates `(ḣA, ḣM)` before the floor (UMB03 Eq. 18,
/// first term): `ḣA = 0.4·hAM·A_AM·S`, `ḣM = 0.6·hAM·f·A_AM·S` with `f = FISO` when
/// LCE > LCEOPT, else 1.
#[inline]
pub fn activation_maintenance_heat(h_am: f64, a_am: f64, length_factor: f64, s: f64) -> (f64, f64) {
    let scale = h_am * a_am * s;
    (
        ACTIVATION_SHARE * scale,
        (1.0 - ACTIVATION_SHARE) * length_factor * scale,
    )
}

/// Shortening heat rate for Ṽ ≤ 0 before activation, length and S scaling (UMB03 Eq. 11):
/// `(1 − FT)·min(−αS_ST·Ṽ, αS_ST·ṼMAX_ST) − FT·αS_FT·Ṽ`, with the slow-twitch cap applied
/// as `cap` says.
#[inline]
pub fn shortening_heat_full(
    v_rel: f64,
    ft: f64,
    alpha_s_st: f64,
    alpha_s_ft: f64,
    vmax_st: f64,
    cap: SlowTwitchCap,
) -> f64 {
    let st_raw = -alpha_s_st * v_rel;
    let st_max = alpha_s_st * vmax_st;
    let st_weighted = match cap {
        SlowTwitchCap::BeforeWeighting => (1.0 - ft) * st_raw.min(st_max),
        SlowTwitchCap::AfterWeighting => ((1.0 - ft) * st_raw).min(st_max),
        SlowTwitchCap::None => (1.0 - ft) * st_raw,
    };
    st_weighted - ft * alpha_s_ft * v_rel
}

/// Lengthening heat rate for Ṽ > 0 before activation, length and S scaling,
/// `αL·Ṽ` (UMB03 Eq. 13).
#[inline]
pub fn lengthening_heat_full(v_rel: f64, alpha_l: f64) -> f64 {
    alpha_l * v_rel
}

/// Mass-specific CE work rate `ẇCE = −FCE·VCE/m`, W/kg (UMB03 Eq. 14): positive while
/// the CE shortens under load, negative while it is stretched.
#[inline]
pub fn work_rate(fce: f64, vce: f64, mass_kg: f64) -> f64 {
    -fce * vce / mass_kg
}
