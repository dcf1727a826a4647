//! CE force-velocity relation: van Soest & Bobbert (1993) with the UMB03 changes.
//!
//! Everything here is normalised: the force `f = FCE/(ACT·FMAX)` (so `f = FISO` when
//! isometric) and the velocity `v = VCE/LCEOPT` in LCEOPT/s, **negative while
//! shortening**.
//!
//! Branches, continuous in value at every joint:
//! * shortening faster than the unloaded speed, `v < −vmax`: `f = 0` (the CE cannot push);
//! * concentric, `−vmax ≤ v ≤ 0`: the Hill hyperbola
//!   `(f + A*)·(BREL − v) = (FISO + A*)·BREL` ([`concentric_force`]);
//! * eccentric, `0 < v ≤ v_lin`: van Soest & Bobbert's hyperbola `f = FISO·Fasympt − C/(v + D)`
//!   with C, D chosen so `f(0) = FISO` and the slope at 0 is `slopfac` times the
//!   concentric one ([`eccentric_constants`]);
//! * `v > v_lin`: the tangent line of the eccentric hyperbola at the force
//!   `ecc_linear_from·FISO·Fasympt` (our treatment of van Soest & Bobbert's `sloplin`,
//!   whose value is unknown): value and slope continuous, so the relation is
//!   invertible for every force ≥ 0.
//!
//! `A* = AREL·AFACTOR`, multiplied by FISO when LCE > LCEOPT, with `AFACTOR = ACT^−0.3`
//! (UMB03). The unloaded shortening speed is then `vmax = BREL·FISO/A*`, which is
//! `ṼMAX·ACT^0.3` at and beyond LCEOPT.
//!
//! [`ForceVelocity::force`] and [`ForceVelocity::velocity`] are exact inverses of each
//! other on `v ≥ −vmax`, `f ≥ 0`.

use crate::params::MuscleParams;
use metab_energy::RECIP_1_PLUS_K_64;

/// Exponent of the activation scaling of AREL: `AFACTOR = ACT^−0.3` (UMB03).
pub const AFACTOR_EXPONENT: f64 = 0.3;

/// Normalised Hill constant `AREL = 0.1 + 0.4·(%FT/100)` (UMB03 Eq. 1, after Winters &
/// Stark 1988), in FMAX.
#[inline]
pub fn arel_from_ft(ft_percent: f64) -> f64 {
    0.1 + 0.4 * (ft_percent / 100.0)
}

/// Normalised Hill constant `BREL = AREL·ṼCE(MAX)` (UMB03 Eq. 2), LCEOPT/s.
#[inline]
pub fn brel_from_arel(arel: f64, vmax_lceopt_per_s: f64) -> f64 {
    arel * vmax_lceopt_per_s
}

/// Activation scaling of AREL, `AFACTOR = ACT^−0.3` (UMB03, replacing van Soest &
/// Bobbert's `FACTOR = min(1, 3.33·ACT)`). Needs ACT > 0.
///
/// Evaluated for `2^−15 ≤ ACT < 2` (every ACT the dynamics produce from ACT_min ≥ 3·10⁻⁵)
/// by table and series instead of `powf`, at a third of the cost: with
/// `ACT = 2^−i·(1 + k/64)·(1 + t)`, `0 ≤ t < 1/64`,
/// `ACT^−0.3 = 2^(0.3·i)·(1 + k/64)^−0.3·(1 + t)^−0.3`, the first two from tables and the
/// last from its Taylor series to t⁸ (truncation below 4·10⁻¹⁸). Within 4 ulp of
/// `powf(−0.3)` there and exactly 1 at ACT = 1 (tested); other values go to `powf`.
#[inline]
pub fn afactor(act: f64) -> f64 {
    let bits = act.to_bits();
    // i = −(unbiased exponent): 0 for [1, 2), 15 for [2^−15, 2^−14); anything else
    // (negative, zero, subnormal, non-finite, ≥ 2, < 2^−15) wraps to ≥ 16
    let i = 1023u64.wrapping_sub(bits >> 52);
    if i >= 16 {
        return act.powf(-AFACTOR_EXPONENT);
    }
    let k = ((bits >> 46) & 63) as usize;
    afactor_series(bits, RECIP_1_PLUS_K_64[k], AF_POW[k], AF_EXP2[i as usize])
}

/// [`afactor`] of `N` activations, the same bits each: the table look-ups of every value
/// first, then the series of all in one loop without branches (which vectorises), then
/// `powf` for any value outside the tables' range.
#[inline]
pub fn afactor_lanes<const N: usize>(act: &[f64; N], out: &mut [f64; N]) {
    let (mut inv, mut pow_k, mut exp2_i) = ([0.0; N], [0.0; N], [0.0; N]);
    // (every i < 16 exactly when their bitwise or is: an i ≥ 16 has a bit ≥ 16 set)
    let mut i_or = 0u64;
    for j in 0..N {
        let bits = act[j].to_bits();
        let i = 1023u64.wrapping_sub(bits >> 52);
        i_or |= i;
        // (an index in range for every value; those out of range are replaced below)
        let i = (i & 15) as usize;
        let k = ((bits >> 46) & 63) as usize;
        inv[j] = RECIP_1_PLUS_K_64[k];
        pow_k[j] = AF_POW[k];
        exp2_i[j] = AF_EXP2[i];
    }
    for j in 0..N {
        out[j] = afactor_series(act[j].to_bits(), inv[j], pow_k[j], exp2_i[j]);
    }
    if i_or >= 16 {
        for j in 0..N {
            if 1023u64.wrapping_sub(act[j].to_bits() >> 52) >= 16 {
                out[j] = act[j].powf(-AFACTOR_EXPONENT);
            }
        }
    }
}

/// The series part of [`afactor`] for an activation with bits `bits`, given from the
/// tables `1/(1 + k/64)`, `(1 + k/64)^−0.3` and `2^(0.3·i)`.
#[inline(always)]
fn afactor_series(bits: u64, inv: f64, pow_k: f64, exp2_i: f64) -> f64 {
    // the mantissa m in [1, 2) and 1 + k/64, its leading six bits (equal to
    // `1.0 + k as f64 / 64.0`, both exact)
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    let base = f64::from_bits((bits & 0x000f_c000_0000_0000) | 0x3ff0_0000_0000_0000);
    // exact: m and 1 + k/64 share their exponent and leading bits
    let t = (m - base) * inv;
    let c = &AF_SERIES;
    let series = 1.0
        + t * (c[1]
            + t * (c[2]
                + t * (c[3] + t * (c[4] + t * (c[5] + t * (c[6] + t * (c[7] + t * c[8])))))));
    pow_k * series * exp2_i
}

// Tables of `afactor` (generated with 50-digit decimal arithmetic, rounded to nearest).
/// `(1 + k/64)^−0.3`, k = 0..63.
const AF_POW: [f64; 64] = [
    1.0,
    0.9953595443786806,
    0.990810981857111,
    0.986351141190715,
    0.9819770058384671,
    0.9776857042721379,
    0.973474501023012,
    0.9693407884003131,
    0.9652820788222679,
    0.9612959977066783,
    0.957380276873139,
    0.9535327484137156,
    0.9497513389930688,
    0.9460340645427251,
    0.9423790253175113,
    0.9387844012851446,
    0.9352484478226213,
    0.931769491695439,
    0.9283459272978267,
    0.9249762131340876,
    0.9216588685228926,
    0.9183924705079315,
    0.9151756509597428,
    0.9120070938548199,
    0.9088855327192529,
    0.9058097482252098,
    0.9027785659295192,
    0.8997908541444759,
    0.8968455219317799,
    0.893941517211237,
    0.8910778249765,
    0.8882534656107239,
    0.8854674932955561,
    0.8827189945073759,
    0.8800070865951549,
    0.8773309164347248,
    0.8746896591546225,
    0.8720825169290318,
    0.8695087178336631,
    0.8669675147607081,
    0.8644581843892785,
    0.8619800262079887,
    0.8595323615865739,
    0.857114532893644,
    0.854725902657877,
    0.8523658527701298,
    0.8500337837241175,
    0.8477291138934638,
    0.8454512788430708,
    0.843199730672889,
    0.8409739373922906,
    0.8387733823233658,
    0.836597563531564,
    0.834445993282206,
    0.8323181975214802,
    0.8302137153806216,
    0.8281320987020562,
    0.8260729115863601,
    0.8240357299589578,
    0.8220201411555452,
    0.8200257435252822,
    0.8180521460508583,
    0.8160989679845843,
    0.8141658384997125,
];
/// `2^(0.3·i)`, i = 0..15.
const AF_EXP2: [f64; 16] = [
    1.0,
    1.2311444133449163,
    1.515716566510398,
    1.8660659830736148,
    2.29739670999407,
    2.8284271247461903,
    3.4822022531844965,
    4.2870938501451725,
    5.278031643091577,
    6.498019170849884,
    8.0,
    9.84915530675933,
    12.125732532083184,
    14.928527864588919,
    18.37917367995256,
    22.627416997969522,
];
/// Taylor coefficients of `(1 + t)^−0.3`: `binom(−0.3, n)`, n = 0..8.
const AF_SERIES: [f64; 9] = [
    1.0,
    -0.3,
    0.195,
    -0.1495,
    0.1233375,
    -0.10607025,
    0.0936953875,
    -0.08432584875,
    0.076947336984375,
];

/// Effective Hill constant `A* = AREL·AFACTOR`, times FISO when LCE > LCEOPT (van Soest &
/// Bobbert 1993 length dependence, kept by UMB03), in FMAX.
#[inline]
pub fn a_star(arel: f64, afactor: f64, fiso: f64, beyond_optimum: bool) -> f64 {
    if beyond_optimum {
        arel * afactor * fiso
    } else {
        arel * afactor
    }
}

/// Unloaded shortening speed `BREL·FISO/A*`, LCEOPT/s (positive): where the concentric
/// hyperbola reaches zero force.
#[inline]
pub fn unloaded_shortening_speed(fiso: f64, a_star: f64, brel: f64) -> f64 {
    brel * fiso / a_star
}

/// Concentric Hill hyperbola `(f + A*)·(BREL − v) = (FISO + A*)·BREL` solved for the
/// force, `f = (FISO·BREL + A*·v)/(BREL − v)` (van Soest & Bobbert 1993; UMB03 Hill form
/// normalised by ACT), for `v ≤ 0`. Below `−vmax` this is negative: callers clamp.
#[inline]
pub fn concentric_force(v: f64, fiso: f64, a_star: f64, brel: f64) -> f64 {
    (fiso * brel + a_star * v) / (brel - v)
}

/// Inverse of [`concentric_force`]: `v = BREL·(f − FISO)/(f + A*)`, for `0 ≤ f ≤ FISO`.
#[inline]
pub fn concentric_velocity(f: f64, fiso: f64, a_star: f64, brel: f64) -> f64 {
    brel * (f - fiso) / (f + a_star)
}

/// Constants `(C, D)` of van Soest & Bobbert's eccentric hyperbola
/// `f = FISO·Fasympt − C/(v + D)`: `D = FISO·(Fasympt − 1)·BREL/(slopfac·(FISO + A*))`,
/// `C = FISO·(Fasympt − 1)·D`, so that `f(0) = FISO` and `df/dv(0) = slopfac·(FISO + A*)/BREL`,
/// `slopfac` times the concentric slope at 0.
#[inline]
pub fn eccentric_constants(
    fiso: f64,
    a_star: f64,
    brel: f64,
    fasympt: f64,
    slopfac: f64,
) -> (f64, f64) {
    let d = fiso * (fasympt - 1.0) * brel / (slopfac * (fiso + a_star));
    (fiso * (fasympt - 1.0) * d, d)
}

/// Eccentric hyperbola `f = f_asympt − C/(v + D)` (van Soest & Bobbert 1993), `v ≥ 0`,
/// with `f_asympt = FISO·Fasympt`.
#[inline]
pub fn eccentric_force(v: f64, f_asympt: f64, c: f64, d: f64) -> f64 {
    f_asympt - c / (v + d)
}

/// Inverse of [`eccentric_force`]: `v = C/(f_asympt − f) − D`, for `FISO ≤ f < f_asympt`.
#[inline]
pub fn eccentric_velocity(f: f64, f_asympt: f64, c: f64, d: f64) -> f64 {
    c / (f_asympt - f) - d
}

/// The force-velocity relation at one active state and CE length.
///
/// Holds FISO, A* and the shape constants; the branch constants (C, D, the start of the
/// linear continuation) are computed on demand by the branch that needs them, so that
/// building one and evaluating it once costs only the arithmetic of that branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceVelocity {
    fiso: f64,
    a_star: f64,
    /// dA*/dFISO: AREL·AFACTOR beyond LCEOPT, else 0.
    a_star_per_fiso: f64,
    brel: f64,
    fasympt: f64,
    slopfac: f64,
    lin_from: f64,
}

/// Constants of the eccentric hyperbola `f = f_asympt − c/(v + d)`.
#[derive(Clone, Copy)]
struct Eccentric {
    c: f64,
    d: f64,
    f_asympt: f64,
    /// Force where the linear continuation starts.
    f_lin: f64,
}

/// The linear continuation `f = f_lin + k·(v − v_lin)`.
#[derive(Clone, Copy)]
struct Linear {
    v_lin: f64,
    k: f64,
}

impl ForceVelocity {
    /// The relation at normalised isometric force `fiso` and effective Hill constant
    /// `a_star` (see [`a_star`]); `a_star_per_fiso` is dA*/dFISO (AREL·AFACTOR beyond
    /// LCEOPT, 0 otherwise) and only matters for the implicit update's Jacobian.
    /// Needs `fiso > 0`, `a_star > 0`, `brel > 0`, `fasympt > 1`, `slopfac > 0`,
    /// `1/fasympt < ecc_linear_from < 1` (as [`MuscleParams`] guarantees).
    #[inline]
    pub fn new(
        fiso: f64,
        a_star: f64,
        a_star_per_fiso: f64,
        brel: f64,
        fasympt: f64,
        slopfac: f64,
        ecc_linear_from: f64,
    ) -> Self {
        ForceVelocity {
            fiso,
            a_star,
            a_star_per_fiso,
            brel,
            fasympt,
            slopfac,
            lin_from: ecc_linear_from,
        }
    }

    /// The relation of muscle `p` at CE length `lce` (m), given `afactor` = ACT^−0.3
    /// (see [`afactor`]).
    #[inline]
    pub fn of_muscle(p: &MuscleParams, afactor: f64, lce: f64) -> Self {
        ForceVelocity::of_muscle_at_fiso(p, afactor, lce, p.fiso_at(lce).0)
    }

    /// As [`ForceVelocity::of_muscle`] with FISO at `lce` already known.
    #[inline]
    pub(crate) fn of_muscle_at_fiso(p: &MuscleParams, afactor: f64, lce: f64, phi: f64) -> Self {
        let s = p.spec();
        let beyond = lce > s.lce_opt_m;
        let a_base = p.arel() * afactor;
        ForceVelocity::new(
            phi,
            a_star(p.arel(), afactor, phi, beyond),
            if beyond { a_base } else { 0.0 },
            p.brel(),
            s.fasympt,
            s.slopfac,
            s.ecc_linear_from,
        )
    }

    #[inline]
    fn eccentric(&self) -> Eccentric {
        let (c, d) = eccentric_constants(
            self.fiso,
            self.a_star,
            self.brel,
            self.fasympt,
            self.slopfac,
        );
        let f_asympt = self.fiso * self.fasympt;
        Eccentric {
            c,
            d,
            f_asympt,
            f_lin: self.lin_from * f_asympt,
        }
    }

    #[inline]
    fn linear(e: &Eccentric) -> Linear {
        let gap = e.f_asympt - e.f_lin;
        Linear {
            v_lin: eccentric_velocity(e.f_lin, e.f_asympt, e.c, e.d),
            k: gap * gap / e.c,
        }
    }

    /// FISO at this length.
    #[inline]
    pub fn fiso(&self) -> f64 {
        self.fiso
    }

    /// A* at this state and length, FMAX.
    #[inline]
    pub fn a_star(&self) -> f64 {
        self.a_star
    }

    /// Unloaded shortening speed, LCEOPT/s (positive).
    #[inline]
    pub fn unloaded_speed(&self) -> f64 {
        unloaded_shortening_speed(self.fiso, self.a_star, self.brel)
    }

    /// Velocity `v_lin` (LCEOPT/s) beyond which the eccentric branch is linear.
    #[inline]
    pub fn linear_from_velocity(&self) -> f64 {
        Self::linear(&self.eccentric()).v_lin
    }

    /// Normalised CE force `f = FCE/(ACT·FMAX)` at normalised velocity `v` (LCEOPT/s),
    /// for any `v`; zero when shortening faster than the unloaded speed.
    #[inline]
    pub fn force(&self, v: f64) -> f64 {
        if v <= 0.0 {
            // v ≤ −vmax ⇔ FISO·BREL + A*·v ≤ 0.
            concentric_force(v, self.fiso, self.a_star, self.brel).max(0.0)
        } else {
            let e = self.eccentric();
            let f = eccentric_force(v, e.f_asympt, e.c, e.d);
            if f <= e.f_lin {
                f
            } else {
                let l = Self::linear(&e);
                e.f_lin + l.k * (v - l.v_lin)
            }
        }
    }

    /// Normalised CE velocity `v` (LCEOPT/s) at normalised force `f = FCE/(ACT·FMAX)`:
    /// the inverse of [`ForceVelocity::force`], defined for every `f ≥ 0` (a negative `f`
    /// is treated as 0).
    #[inline]
    pub fn velocity(&self, f: f64) -> f64 {
        if f <= self.fiso {
            concentric_velocity(f.max(0.0), self.fiso, self.a_star, self.brel)
        } else {
            let e = self.eccentric();
            if f <= e.f_lin {
                eccentric_velocity(f, e.f_asympt, e.c, e.d)
            } else {
                let l = Self::linear(&e);
                l.v_lin + (f - e.f_lin) / l.k
            }
        }
    }

    /// Slope `df/dv` of [`ForceVelocity::force`], 1/(LCEOPT/s): zero below −vmax, the
    /// concentric slope at v = 0 (the eccentric one is `slopfac` times larger just above).
    #[inline]
    pub fn slope(&self, v: f64) -> f64 {
        if v <= 0.0 && concentric_force(v, self.fiso, self.a_star, self.brel) <= 0.0 {
            0.0
        } else {
            self.partials(v).1
        }
    }

    /// `(f, ∂f/∂v, ∂f/∂FISO)` of the force-velocity relation with the concentric
    /// hyperbola continued below `−vmax` (negative force there, strictly increasing in v):
    /// the residual function of the implicit update. `∂f/∂FISO` is the total derivative,
    /// including A*'s dependence on FISO beyond LCEOPT.
    #[inline]
    pub(crate) fn partials(&self, v: f64) -> (f64, f64, f64) {
        let (phi, a, s, b) = (self.fiso, self.a_star, self.a_star_per_fiso, self.brel);
        if v <= 0.0 {
            let inv = 1.0 / (b - v);
            let f = (phi * b + a * v) * inv;
            (f, b * (a + phi) * inv * inv, (b + s * v) * inv)
        } else {
            let e = self.eccentric();
            // Total derivatives w.r.t. FISO of the eccentric constants.
            // D = κ·FISO/(FISO + A*) with κ = (Fasympt − 1)·BREL/slopfac, so
            // dD/dFISO = κ·(A* − FISO·dA*/dFISO)/(FISO + A*)² = D·(A* − FISO·s)/(FISO·(FISO + A*)).
            let fa1 = self.fasympt - 1.0;
            let d_d = e.d * (a - phi * s) / (phi * (phi + a));
            let d_c = fa1 * (e.d + phi * d_d);
            let vd = v + e.d;
            let inv_vd = 1.0 / vd;
            let f_hyp = e.f_asympt - e.c * inv_vd;
            if f_hyp <= e.f_lin {
                let df = self.fasympt - (d_c * vd - e.c * d_d) * inv_vd * inv_vd;
                (f_hyp, e.c * inv_vd * inv_vd, df)
            } else {
                let l = Self::linear(&e);
                let mu = (1.0 - self.lin_from) * self.fasympt;
                let gap = mu * phi;
                let d_vlin = d_c / gap - e.c / (gap * phi) - d_d;
                let d_k = 2.0 * mu * gap / e.c - gap * gap * d_c / (e.c * e.c);
                let f = e.f_lin + l.k * (v - l.v_lin);
                let df = self.lin_from * self.fasympt + d_k * (v - l.v_lin) - l.k * d_vlin;
                (f, l.k, df)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// The table-and-series AFACTOR is `ACT^−0.3` to within 4 ulp of `powf` wherever it
    /// applies, exactly 1 at full activation, and `powf` itself elsewhere.
    #[test]
    fn afactor_is_act_to_the_minus_0_3() {
        let mut worst = 0;
        let n = 400_000;
        for i in 0..=n {
            // uniform on [1e-4, 1] and log-uniform on [2^-15, 2)
            let lin = 1e-4 + (1.0 - 1e-4) * i as f64 / n as f64;
            let log = (2f64).powf(-15.0 + 16.0 * i as f64 / n as f64) * (1.0 - 1e-16);
            for x in [lin, log] {
                worst = worst.max(ulps(afactor(x), x.powf(-AFACTOR_EXPONENT)));
            }
        }
        assert!(worst <= 4, "worst {worst} ulp");
        assert_eq!(afactor(1.0), 1.0);
        assert_eq!(afactor(0.5), 0.5f64.powf(-0.3));
        for x in [1e-6, 2f64.powi(-15) * 0.999, 2.0, 7.5, 1e300, 5e-324] {
            assert_eq!(afactor(x).to_bits(), x.powf(-0.3).to_bits(), "{x}");
        }
        assert!(afactor(0.0).is_infinite() && afactor(-0.5).is_nan() && afactor(f64::NAN).is_nan());
    }

    /// The lanes give `afactor` of each value bit for bit, in and out of the tables' range.
    #[test]
    fn afactor_lanes_equal_afactor() {
        let x = [
            0.01,
            0.5,
            1.0,
            0.999,
            2f64.powi(-15),
            0.0,
            3.0,
            0.73,
            1e-6,
            0.25,
            1.5,
            0.0421,
            f64::NAN,
            0.9,
            0.11,
            0.6,
        ];
        let mut out = [0.0; 16];
        afactor_lanes(&x, &mut out);
        assert_eq!(out.map(f64::to_bits), x.map(|v| afactor(v).to_bits()));
        let n = 4096;
        for j in 0..n / 8 {
            let y: [f64; 8] = std::array::from_fn(|i| 1e-4 + (8 * j + i) as f64 / n as f64);
            let mut out = [0.0; 8];
            afactor_lanes(&y, &mut out);
            assert_eq!(out.map(f64::to_bits), y.map(|v| afactor(v).to_bits()));
        }
    }

    /// The implicit update's Jacobian uses `partials`: check ∂f/∂v and the total ∂f/∂FISO
    /// against central differences on every branch, on both sides of LCEOPT.
    #[test]
    fn partials_match_finite_differences() {
        let (brel, fasympt, slopfac, lin) = (3.36, 1.5, 2.0, 0.95);
        let a_base = 0.28 * 0.01f64.powf(-0.3);
        let make = |phi: f64, beyond: bool| {
            let a = if beyond { a_base * phi } else { a_base };
            ForceVelocity::new(
                phi,
                a,
                if beyond { a_base } else { 0.0 },
                brel,
                fasympt,
                slopfac,
                lin,
            )
        };
        for &beyond in &[false, true] {
            for &phi in &[0.3, 0.7, 1.0] {
                let fv = make(phi, beyond);
                let vs = [
                    -0.9 * fv.unloaded_speed(),
                    -0.3,
                    0.05,
                    0.5 * fv.linear_from_velocity(),
                    2.0 * fv.linear_from_velocity() + 1.0,
                ];
                for &v in &vs {
                    let (f, f_v, f_phi) = fv.partials(v);
                    let hv = 1e-7;
                    let fd_v = (fv.partials(v + hv).0 - fv.partials(v - hv).0) / (2.0 * hv);
                    let hp = 1e-7;
                    let fd_phi = (make(phi + hp, beyond).partials(v).0
                        - make(phi - hp, beyond).partials(v).0)
                        / (2.0 * hp);
                    assert!((f - fv.force(v)).abs() < 1e-12, "value at v={v}");
                    assert!(
                        (f_v - fd_v).abs() < 1e-6 * (1.0 + fd_v.abs()),
                        "df/dv at phi={phi} v={v}: {f_v} vs {fd_v}"
                    );
                    assert!(
                        (f_phi - fd_phi).abs() < 1e-6 * (1.0 + fd_phi.abs()),
                        "df/dphi at phi={phi} beyond={beyond} v={v}: {f_phi} vs {fd_phi}"
                    );
                }
            }
        }
    }
}
