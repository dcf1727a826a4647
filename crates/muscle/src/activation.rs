//! Activation dynamics: STIM → ACT, first order (He, Levine & Loeb 1991, as used by UMB03).
//!
//! `dACT/dt = (u − ACT)·(c1·u + c2)` with `u = clamp(STIM, ACT_min, 1)`.
//!
//! For constant `u` this is linear in ACT with rate `k = c1·u + c2`, so
//! `ACT(t) = u + (ACT(0) − u)·exp(−k·t)`:
//! * full excitation (u = 1): `k = c1 + c2 = 1/τACT` exactly, so from rest ACT covers
//!   1 − 1/e of the way to 1 in exactly τACT;
//! * no excitation (STIM = 0, u = ACT_min): `k = c2 + c1·ACT_min`, so ACT covers 1 − 1/e
//!   of the way down to ACT_min in `τDEACT / (1 + ACT_min·(τDEACT/τACT − 1))`, which is
//!   τDEACT to within ACT_min·|τDEACT/τACT − 1| (0.1–0.2 % for the UMB03 muscles).
//!
//! The minimum active state enters by raising the excitation to at least ACT_min, so ACT
//! relaxes towards ACT_min (never below, if it starts at or above it) and the dynamics
//! keep their form.

/// UMB03 Eq. 4 intercept A1 for τACT, ms.
pub const EQ4_T_ACT_A1_MS: f64 = 80.0;
/// UMB03 Eq. 4 slope A2 for τACT, ms per %FT.
pub const EQ4_T_ACT_A2_MS: f64 = 0.47;
/// UMB03 Eq. 4 intercept A1 for τDEACT, ms.
pub const EQ4_T_DEACT_A1_MS: f64 = 90.0;
/// UMB03 Eq. 4 slope A2 for τDEACT, ms per %FT.
pub const EQ4_T_DEACT_A2_MS: f64 = 0.56;

/// Time constants from fibre type, `τ = A1 − A2·%FT` (UMB03 Eq. 4), returned as
/// `(τACT, τDEACT)` in seconds.
#[inline]
pub fn time_constants_eq4(ft_percent: f64) -> (f64, f64) {
    (
        (EQ4_T_ACT_A1_MS - EQ4_T_ACT_A2_MS * ft_percent) * 1e-3,
        (EQ4_T_DEACT_A1_MS - EQ4_T_DEACT_A2_MS * ft_percent) * 1e-3,
    )
}

/// Rate constants of the activation dynamics, `c2 = 1/τDEACT`, `c1 = 1/τACT − c2`
/// (UMB03 Eq. 3), returned as `(c1, c2)` in 1/s; `t_act_s` and `t_deact_s` in s.
#[inline]
pub fn rate_constants(t_act_s: f64, t_deact_s: f64) -> (f64, f64) {
    let c2 = 1.0 / t_deact_s;
    (1.0 / t_act_s - c2, c2)
}

/// The excitation the activation dynamics see: STIM raised to at least ACT_min (the
/// non-zero resting active state UMB03 requires) and capped at 1.
#[inline]
pub fn effective_stim(stim: f64, act_min: f64) -> f64 {
    // clamp(STIM, ACT_min, 1) by two selects (a max and a min; f64::clamp also checks
    // its bounds); NaN stays NaN
    let u = if stim < act_min { act_min } else { stim };
    if u > 1.0 {
        1.0
    } else {
        u
    }
}

/// First-order activation dynamics `dACT/dt = (u − ACT)·(c1·u + c2)` (UMB03 text before
/// Eq. 3, after He, Levine & Loeb 1991), 1/s; `u` from [`effective_stim`].
#[inline]
pub fn activation_derivative(u: f64, act: f64, c1: f64, c2: f64) -> f64 {
    (u - act) * (c1 * u + c2)
}

/// Exact solution of [`activation_derivative`] over `dt` seconds for constant `u`:
/// `ACT(dt) = u + (ACT − u)·exp(−(c1·u + c2)·dt)`.
#[inline]
pub fn activation_step_exact(u: f64, act: f64, c1: f64, c2: f64, dt: f64) -> f64 {
    u + (act - u) * (-(c1 * u + c2) * dt).exp()
}
