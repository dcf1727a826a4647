//! `x^0.6` by table and series, for the activation-maintenance scaling `A_AM = A^0.6`
//! ([`crate::heat::a_am`], UMB03 Eq. 16), which a simulation evaluates for every muscle in
//! every step.
//!
//! For `2^−15 ≤ x < 2` (every activation scaling A of a muscle with ACT_min ≥ 6·10⁻⁵:
//! A ≥ ACT/2) write `x = 2^−i·(1 + k/64)·(1 + t)` with `0 ≤ i ≤ 15`, `0 ≤ k ≤ 63`,
//! `0 ≤ t < 1/64`; then `x^0.6 = 2^(−0.6·i)·(1 + k/64)^0.6·(1 + t)^0.6`, the first two
//! factors from tables and the last from its Taylor series to t⁸ (truncation below
//! 5·10⁻¹⁹). Error bound: within 4 ulp of `f64::powf(x, 0.6)` (relative error below
//! 1·10⁻¹⁵, tested over the range), exactly 1 at `x = 1`. Other arguments (0, subnormal,
//! negative, non-finite, ≥ 2, < 2^−15) go to `powf` itself.
//!
//! The tables were generated with 50-digit decimal arithmetic (Python `decimal`) and
//! rounded to nearest; the series coefficients `binom(0.6, n)` are exact rationals rounded
//! to nearest.

/// `x^0.6` (see the [module docs](self) for the method and its error bound).
#[inline]
pub(crate) fn pow_0_6(x: f64) -> f64 {
    let bits = x.to_bits();
    // i = −(unbiased exponent): 0 for [1, 2), 15 for [2^−15, 2^−14); anything else
    // (negative, zero, subnormal, non-finite, ≥ 2, < 2^−15) wraps to ≥ 16
    let i = 1023u64.wrapping_sub(bits >> 52);
    if i >= 16 {
        return x.powf(0.6);
    }
    let k = ((bits >> 46) & 63) as usize;
    series(bits, RECIP_1_PLUS_K_64[k], POW[k] * EXP2[i as usize])
}

/// [`pow_0_6`] of `N` values, the same bits each: the table look-ups of every value first,
/// then the series of all in one loop without branches (which vectorises), then `powf`
/// for any value outside the tables' range.
#[inline]
pub(crate) fn pow_0_6_lanes<const N: usize>(x: &[f64; N], out: &mut [f64; N]) {
    let (mut inv, mut p) = ([0.0; N], [0.0; N]);
    // (every i < 16 exactly when their bitwise or is: an i ≥ 16 has a bit ≥ 16 set)
    let mut i_or = 0u64;
    for j in 0..N {
        let bits = x[j].to_bits();
        let i = 1023u64.wrapping_sub(bits >> 52);
        i_or |= i;
        // (an index in range for every value; those out of range are replaced below)
        let i = (i & 15) as usize;
        let k = ((bits >> 46) & 63) as usize;
        inv[j] = RECIP_1_PLUS_K_64[k];
        p[j] = POW[k] * EXP2[i];
    }
    for j in 0..N {
        out[j] = series(x[j].to_bits(), inv[j], p[j]);
    }
    if i_or >= 16 {
        for j in 0..N {
            if 1023u64.wrapping_sub(x[j].to_bits() >> 52) >= 16 {
                out[j] = x[j].powf(0.6);
            }
        }
    }
}

/// The series part of [`pow_0_6`] for `x` with bits `bits`, given from the tables
/// `1/(1 + k/64)` and `p = (1 + k/64)^0.6·2^(−0.6·i)`.
#[inline(always)]
fn series(bits: u64, inv: f64, p: f64) -> f64 {
    // the mantissa m in [1, 2) and 1 + k/64, its leading six bits (equal to
    // `1.0 + k as f64 / 64.0`, both exact)
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    let base = f64::from_bits((bits & 0x000f_c000_0000_0000) | 0x3ff0_0000_0000_0000);
    // exact: m and 1 + k/64 share their exponent and leading bits
    let t = (m - base) * inv;
    let c = &SERIES;
    // (1 + t)^0.6 − 1, kept apart from the 1 so that its rounding is relative to itself
    let series_m1 = t
        * (c[1]
            + t * (c[2]
                + t * (c[3] + t * (c[4] + t * (c[5] + t * (c[6] + t * (c[7] + t * c[8])))))));
    p + p * series_m1
}

/// `(1 + k/64)^0.6`, k = 0..63.
const POW: [f64; 64] = [
    1.0,
    1.0093459147663688,
    1.018634490106604,
    1.0278669387264774,
    1.0370444300164117,
    1.0461680922111765,
    1.055239014412241,
    1.06425824848335,
    1.0732268108289416,
    1.0821456840641672,
    1.0910158185845167,
    1.0998381340423509,
    1.1086135207370322,
    1.1173428409247734,
    1.1260269300538224,
    1.1346665979301414,
    1.143262629818316,
    1.151815787482061,
    1.1603268101683355,
    1.1687964155387764,
    1.1772253005518665,
    1.1856141422989992,
    1.193963598797363,
    1.2022743097423483,
    1.2105468972219857,
    1.2187819663957407,
    1.22698010613982,
    1.2351418896609991,
    1.2432678750808317,
    1.251358605991976,
    1.259414611988256,
    1.2674364091699617,
    1.275424500625791,
    1.2833793768927504,
    1.291301516395233,
    1.2991913858644224,
    1.3070494407390916,
    1.314876125548802,
    1.3226718742804395,
    1.3304371107289703,
    1.338172248833238,
    1.3458776929975842,
    1.3535538384000132,
    1.3612010712875904,
    1.368819769259713,
    1.3764103015398634,
    1.38397302923641,
    1.3915083055929955,
    1.399016476229016,
    1.406497879370671,
    1.4139528460730293,
    1.421381700433541,
    1.4287847597973933,
    1.436162334955089,
    1.4435147303326075,
    1.4508422441744886,
    1.4581451687201539,
    1.465423790373777,
    1.4726783898679854,
    1.4799092424216662,
    1.4871166178921387,
    1.4943007809219329,
    1.5014619910804108,
    1.50860050300045,
];
/// `1/(1 + k/64)`, k = 0..63: the reciprocal table of the mantissa split shared by the
/// table-and-series powers (A^0.6 here, AFACTOR = ACT^−0.3 in metab-muscle).
pub const RECIP_1_PLUS_K_64: [f64; 64] = [
    1.0,
    0.9846153846153847,
    0.9696969696969697,
    0.9552238805970149,
    0.9411764705882353,
    0.927536231884058,
    0.9142857142857143,
    0.9014084507042254,
    0.8888888888888888,
    0.8767123287671232,
    0.8648648648648649,
    0.8533333333333334,
    0.8421052631578947,
    0.8311688311688312,
    0.8205128205128205,
    0.810126582278481,
    0.8,
    0.7901234567901234,
    0.7804878048780488,
    0.7710843373493976,
    0.7619047619047619,
    0.7529411764705882,
    0.7441860465116279,
    0.735632183908046,
    0.7272727272727273,
    0.7191011235955056,
    0.7111111111111111,
    0.7032967032967034,
    0.6956521739130435,
    0.6881720430107527,
    0.6808510638297872,
    0.6736842105263158,
    0.6666666666666666,
    0.6597938144329897,
    0.6530612244897959,
    0.6464646464646465,
    0.64,
    0.6336633663366337,
    0.6274509803921569,
    0.6213592233009708,
    0.6153846153846154,
    0.6095238095238096,
    0.6037735849056604,
    0.5981308411214953,
    0.5925925925925926,
    0.5871559633027523,
    0.5818181818181818,
    0.5765765765765766,
    0.5714285714285714,
    0.5663716814159292,
    0.5614035087719298,
    0.5565217391304348,
    0.5517241379310345,
    0.5470085470085471,
    0.5423728813559322,
    0.5378151260504201,
    0.5333333333333333,
    0.5289256198347108,
    0.5245901639344263,
    0.5203252032520326,
    0.5161290322580645,
    0.512,
    0.5079365079365079,
    0.5039370078740157,
];
/// `2^(−0.6·i)`, i = 0..15.
const EXP2: [f64; 16] = [
    1.0,
    0.6597539553864471,
    0.43527528164806206,
    0.2871745887492588,
    0.18946457081379975,
    0.125,
    0.08246924442330589,
    0.05440941020600776,
    0.03589682359365735,
    0.02368307135172497,
    0.015625,
    0.010308655552913236,
    0.00680117627575097,
    0.004487102949207168,
    0.002960383918965621,
    0.001953125,
];
/// Taylor coefficients of `(1 + t)^0.6`: `binom(0.6, n)`, n = 0..8.
const SERIES: [f64; 9] = [
    1.0,
    0.6,
    -0.12,
    0.056,
    -0.0336,
    0.022848,
    -0.0167552,
    0.01292544,
    -0.010340352,
];

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Within 4 ulp of `powf(0.6)` (relative error < 1e-15) over the table's range, uniform
    /// on the activations a simulation produces and log-uniform on all of `[2^−15, 2)`;
    /// exact at 1 and at the table's nodes; `powf` itself outside.
    #[test]
    fn pow_0_6_is_powf_to_within_4_ulp() {
        let mut worst = 0;
        let mut worst_rel: f64 = 0.0;
        let n = 400_000;
        for j in 0..=n {
            let lin = 0.005 + (1.0 - 0.005) * j as f64 / n as f64;
            let log = (2f64).powf(-15.0 + 16.0 * j as f64 / n as f64) * (1.0 - 1e-16);
            for x in [lin, log] {
                let (got, want) = (pow_0_6(x), x.powf(0.6));
                worst = worst.max(ulps(got, want));
                worst_rel = worst_rel.max(((got - want) / want).abs());
            }
        }
        assert!(worst <= 4, "worst {worst} ulp");
        assert!(worst_rel < 1e-15, "worst relative error {worst_rel:e}");
        assert_eq!(pow_0_6(1.0), 1.0);
        assert_eq!(pow_0_6(0.5), 0.5f64.powf(0.6));
        for x in [0.0, 1e-6, 2f64.powi(-15) * 0.999, 2.0, 7.5, 1e300, 5e-324] {
            assert_eq!(pow_0_6(x).to_bits(), x.powf(0.6).to_bits(), "{x}");
        }
        assert!(pow_0_6(-0.5).is_nan() && pow_0_6(f64::NAN).is_nan());
        assert_eq!(pow_0_6(f64::INFINITY), f64::INFINITY);
    }

    /// The lanes give `pow_0_6` of each value bit for bit, in and out of the tables' range.
    #[test]
    fn lanes_equal_pow_0_6() {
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
        pow_0_6_lanes(&x, &mut out);
        for i in 0..16 {
            assert_eq!(out[i].to_bits(), pow_0_6(x[i]).to_bits(), "{}", x[i]);
        }
        let n = 4096;
        for j in 0..n / 8 {
            let y: [f64; 8] = std::array::from_fn(|i| 1e-4 + (8 * j + i) as f64 / n as f64);
            let mut out = [0.0; 8];
            pow_0_6_lanes(&y, &mut out);
            assert_eq!(out.map(f64::to_bits), y.map(|v| pow_0_6(v).to_bits()));
        }
    }
}
