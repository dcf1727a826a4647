//! UCHIDA16: the "Umberger 2010" model as OpenSim's `Umberger2010MuscleMetabolicsProbe`
//! computes it at its default settings, used by Uchida, Hicks, Dembia & Delp (2016),
//! *Stretching your energetic budget*, PLoS ONE 11(3):e0150378 (restated in
//! `energy-variants.md`).
//!
//! UMB03's structure ([`crate::heat`]) with:
//! - excitation-dependent fibre recruitment ([`recruited_slow_fraction`]) in place of the
//!   slow-twitch fraction in `hAM` and in the shortening heat;
//! - the lengthening coefficient `4·αS_ST` and negative work kept (as UMB03);
//! - the slow-twitch cap on the unweighted term, then weighting by the recruited fraction;
//! - FISO on both shortening and lengthening heat beyond LCEOPT, the 1 W/kg floor on heat
//!   after S (as UMB03 by default);
//! - no negative muscle power ([`clamp_negative_total`]);
//! - ṼMAX_FT taken from the muscle model (OpenSim's muscles use 10 LCEOPT/s; ours default
//!   to 12): [`crate::EnergyOptions::vmax_ft`].

use crate::smooth::{Exact, Switches};

/// Recruited slow-twitch fraction (the recruitment model OpenSim takes from Bhargava et al.
/// 2004): `r_eff = r·sin(πu/2) / (r·sin(πu/2) + f·(1 − cos(πu/2)))` with `f = 1 − r`, and
/// `r_eff = 1` at u = 0 for every r, r = 0 (no slow fibres) included.
///
/// Evaluated as the equal `r / (r + f·tan(πu/4))`, which is smooth in u and exact at u = 0
/// for r > 0 (the limit u → 0 is 1 there); r = 0 gives 0 for every u > 0.
///
/// Why 1 at u = 0 even for r = 0, where the formula is 0/0 and its limit in u is 0: that is
/// what OpenSim's `Umberger2010MuscleMetabolicsProbe` does (it sets the ratio to 1 when the
/// excitation is 0, before the formula), and so does `energy-variants.md` ("r_eff = 1 at
/// u = 0"); UCHIDA16 is meant to be that probe at its defaults. It also makes r_eff at
/// u = 0 the same for every muscle (no fibres recruited: the resting muscle is costed as
/// slow, the fibres recruited first), continuous in r there. Against OpenSim 4.6 on
/// all-fast muscles at zero excitation, 0 gave up to 42.6 W/kg where OpenSim gives 0
/// (issue 27).
#[inline]
pub fn recruited_slow_fraction(slow_fraction: f64, stim: f64) -> f64 {
    let fast_term = (1.0 - slow_fraction) * (std::f64::consts::FRAC_PI_4 * stim).tan();
    if fast_term == 0.0 {
        // u = 0 (or no fast fibres): only slow fibres, OpenSim's convention
        return 1.0;
    }
    slow_fraction / (slow_fraction + fast_term)
}

/// The top-up of the shortening/lengthening heat that makes a negative total zero
/// (UCHIDA16, OpenSim's `forbid_negative_total_power`): `max(−Ė, 0)`, W/kg.
#[inline]
pub fn clamp_negative_total(total: f64) -> f64 {
    clamp_negative_total_sw(Exact, total)
}

/// [`clamp_negative_total`] over exact or smooth switches (ε in W/kg).
#[inline]
pub(crate) fn clamp_negative_total_sw<S: Switches>(sw: S, total: f64) -> f64 {
    sw.pos(-total, 1.0)
}
