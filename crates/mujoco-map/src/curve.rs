//! MuJoCo's muscle force-length and passive curves, in the engines' versions.

/// MuJoCo's `mjMINVAL` (1e-15), the floor it puts under divisors.
pub const MJ_MINVAL: f64 = 1e-15;

/// Which MuJoCo's force-length curve an actuator runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CurveVersion {
    /// MuJoCo 2.2.2: below `lmin` the curve continues as `1 − ½·((1 − L)/(1 − a))²` and
    /// goes negative ([`force_length_2_2_2`]). Default (the workspace's engine).
    #[default]
    Mujoco222,
    /// MuJoCo 3.x (`mju_muscleGainLength`): 0 outside `[lmin, lmax]` ([`force_length_3`]).
    Mujoco3,
}

/// MuJoCo 2.2.2's muscle force-length curve FL(L) (`mju_muscleGain`, `engine_util_misc.c`
/// at tag 2.2.2): half-quadratics through 0 at `lmin`, 1 at L = 1 and 0 at `lmax`, with
/// joins at `a = (lmin + 1)/2` and `b = (1 + lmax)/2`.
///
/// As in 2.2.2, the first branch tests `lmin ≤ L ≤ a` and the second any `L ≤ 1`, so below
/// `lmin` the curve continues as `1 − ½·((1 − L)/(1 − a))²` and goes negative; above
/// `lmax` it is 0.
#[inline]
pub fn force_length_2_2_2(l: f64, lmin: f64, lmax: f64) -> f64 {
    let a = 0.5 * (lmin + 1.0);
    let b = 0.5 * (1.0 + lmax);
    if l >= lmin && l <= a {
        let x = (l - lmin) / (a - lmin).max(MJ_MINVAL);
        0.5 * x * x
    } else if l <= 1.0 {
        let x = (1.0 - l) / (1.0 - a).max(MJ_MINVAL);
        1.0 - 0.5 * x * x
    } else if l <= b {
        let x = (l - 1.0) / (b - 1.0).max(MJ_MINVAL);
        1.0 - 0.5 * x * x
    } else if l <= lmax {
        let x = (lmax - l) / (lmax - b).max(MJ_MINVAL);
        0.5 * x * x
    } else {
        0.0
    }
}

/// MuJoCo 3.x's force-length curve: [`force_length_2_2_2`] inside `[lmin, lmax]`, 0
/// outside.
#[inline]
pub fn force_length_3(l: f64, lmin: f64, lmax: f64) -> f64 {
    if l < lmin || l > lmax {
        0.0
    } else {
        force_length_2_2_2(l, lmin, lmax)
    }
}

/// MuJoCo's passive muscle force over `F0` (`mju_muscleBias`, the same in 2.2.2 and
/// 3.x): 0 up to L = 1, then a half-quadratic to `fpmax/2` at `b = (1 + lmax)/2`, linear
/// beyond.
#[inline]
pub fn passive_2_2_2(l: f64, lmax: f64, fpmax: f64) -> f64 {
    let b = 0.5 * (1.0 + lmax);
    if l <= 1.0 {
        0.0
    } else if l <= b {
        let x = (l - 1.0) / (b - 1.0).max(MJ_MINVAL);
        fpmax * 0.5 * x * x
    } else {
        let x = (l - b) / (b - 1.0).max(MJ_MINVAL);
        fpmax * (0.5 + x)
    }
}

/// The force-length and passive curves of one muscle with their divisors inverted once
/// (the free functions to within rounding).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Curve {
    lmin: f64,
    lmax: f64,
    a: f64,
    b: f64,
    inv_a_lmin: f64,
    inv_1_a: f64,
    inv_b_1: f64,
    inv_lmax_b: f64,
    fpmax: f64,
    zero_below_lmin: bool,
}

impl Curve {
    pub(crate) fn new(lmin: f64, lmax: f64, fpmax: f64, version: CurveVersion) -> Self {
        let a = 0.5 * (lmin + 1.0);
        let b = 0.5 * (1.0 + lmax);
        Curve {
            lmin,
            lmax,
            a,
            b,
            inv_a_lmin: 1.0 / (a - lmin).max(MJ_MINVAL),
            inv_1_a: 1.0 / (1.0 - a).max(MJ_MINVAL),
            inv_b_1: 1.0 / (b - 1.0).max(MJ_MINVAL),
            inv_lmax_b: 1.0 / (lmax - b).max(MJ_MINVAL),
            fpmax,
            zero_below_lmin: version == CurveVersion::Mujoco3,
        }
    }

    #[inline]
    pub(crate) fn force_length(&self, l: f64) -> f64 {
        if self.zero_below_lmin && l < self.lmin {
            0.0
        } else if l >= self.lmin && l <= self.a {
            let x = (l - self.lmin) * self.inv_a_lmin;
            0.5 * x * x
        } else if l <= 1.0 {
            let x = (1.0 - l) * self.inv_1_a;
            1.0 - 0.5 * x * x
        } else if l <= self.b {
            let x = (l - 1.0) * self.inv_b_1;
            1.0 - 0.5 * x * x
        } else if l <= self.lmax {
            let x = (self.lmax - l) * self.inv_lmax_b;
            0.5 * x * x
        } else {
            0.0
        }
    }

    #[inline]
    pub(crate) fn passive(&self, l: f64) -> f64 {
        if l <= 1.0 {
            0.0
        } else if l <= self.b {
            let x = (l - 1.0) * self.inv_b_1;
            self.fpmax * 0.5 * x * x
        } else {
            let x = (l - self.b) * self.inv_b_1;
            self.fpmax * (0.5 + x)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn versions_differ_only_below_lmin() {
        for i in 0..=300 {
            let l = 0.2 + 1.6 * f64::from(i) / 300.0;
            let (old, new) = (force_length_2_2_2(l, 0.5, 1.6), force_length_3(l, 0.5, 1.6));
            if l < 0.5 {
                assert_eq!(new, 0.0);
                assert!(old < 0.5, "{l}: {old}");
            } else {
                assert_eq!(old, new, "{l}");
            }
            for v in [CurveVersion::Mujoco222, CurveVersion::Mujoco3] {
                let c = Curve::new(0.5, 1.6, 1.3, v);
                let exact = match v {
                    CurveVersion::Mujoco222 => old,
                    CurveVersion::Mujoco3 => new,
                };
                assert!((c.force_length(l) - exact).abs() < 1e-12, "{v:?} {l}");
                assert!((c.passive(l) - passive_2_2_2(l, 1.6, 1.3)).abs() < 1e-12);
            }
        }
        // 2.2.2 goes negative well below lmin; 3.x does not.
        assert!(force_length_2_2_2(0.2, 0.5, 1.6) < 0.0);
    }
}
