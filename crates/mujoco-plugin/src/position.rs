//! The position-stage variant `metab.energy.fast`: MuJoCo computes position-stage
//! sensors before the velocity stage and before `mj_fwdActuation`, and runs nothing
//! extra for them (an acceleration-stage plugin sensor makes `mj_sensorAcc` run
//! `mj_rnePostConstraint` first, which costs more than the energy model on MyoSuite's
//! models). So this variant works out each muscle's actuator velocity (moment · qvel)
//! and force (MuJoCo's own `mju_muscleGain`·act + `mju_muscleBias`, clamped to
//! `forcerange`; 0 when the actuator's group is disabled; both 0 when actuation is
//! disabled, as MuJoCo 3.17 leaves them) as `mj_fwdVelocity` and `mj_fwdActuation` will,
//! within rounding (reciprocals for divisions, the dot product's partial sums in vector
//! lanes: a few ulps, and 4e-16 relative in the sensor's outputs on the test models).
//!
//! Per step it reads, per group of eight muscles, one record of their parameters by
//! field: the dot products and loads muscle by muscle, then the curves, force and
//! energy-model state over the lanes in vectors without branches (a muscle's curve
//! segment is data, which branch prediction guesses badly over many muscles).
//!
//! Refused at load, because the force could not be reproduced: a measured muscle with
//! `actearly` (its force uses the next activation, from `act_dot`), or on a tendon with
//! actuator force limits (`actuatorfrcrange`: the force is scaled by all actuators on
//! that tendon). With sleeping enabled the outputs are NaN (a sleeping actuator's
//! force is 0). What it cannot see, by being computed before `mj_step1` returns: a
//! control written between `mj_step1` and `mj_step2` or by `mjcb_control` (read a step
//! late), and perturbations of ctrl, act or qvel in `mjd_transitionFD` (their sensor
//! derivatives are 0); `metab.energy` sees both.

use std::ffi::c_int;

use crate::instance::{Lanes, LANES};

/// MuJoCo's `mjMINVAL`.
const MINVAL: f64 = 1e-15;

/// MuJoCo's `mjMAX(mjMINVAL, x)` (`x` when it is NaN, unlike `f64::max`).
#[inline(always)]
fn max_minval(x: f64) -> f64 {
    if MINVAL > x {
        MINVAL
    } else {
        x
    }
}

/// One actuator's parameters of `mju_muscleGain` and `mju_muscleBias` of MuJoCo 3.17
/// (`engine_util_misc.c`), with everything that depends only on them worked out once:
/// each division by a parameter is a multiplication by its reciprocal, and FL's two
/// halves each use one reciprocal (a − lmin = 1 − a and b − 1 = lmax − b up to
/// rounding), so the values are within a few ulps of MuJoCo's, not the same bits
/// (`gain_and_bias_are_mujocos` checks them against MuJoCo's own). For a `<muscle>`
/// (whose compiler copies the gain parameters into the bias parameters) the bias's
/// length parameters are the gain's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MuscleParams {
    lr0: f64,
    /// 1 / mjMAX(mjMINVAL, L0)
    inv_l0: f64,
    g_range0: f64,
    lmin: f64,
    lmax: f64,
    /// 1 / mjMAX(mjMINVAL, 1 − a) and 1 / mjMAX(mjMINVAL, b − 1), a = (lmin + 1)/2,
    /// b = (1 + lmax)/2
    inv_left: f64,
    inv_right: f64,
    /// 1 / mjMAX(mjMINVAL, L0·vmax)
    inv_l0_vmax: f64,
    /// −force (scaled by acc0 when negative)
    neg_force: f64,
    fvmax: f64,
    /// 1 / mjMAX(mjMINVAL, fvmax − 1)
    inv_y: f64,
    /// The bias's range[0] and 1 / mjMAX(mjMINVAL, its L0)
    p_range0: f64,
    p_inv_l0: f64,
    /// The bias's b = (1 + lmax)/2 and 1 / mjMAX(mjMINVAL, b − 1)
    p_b: f64,
    p_inv_b_1: f64,
    /// −force·fpmax of the bias parameters
    pub(crate) p_neg_force_fpmax: f64,
}

impl MuscleParams {
    /// One actuator's parameters from its `lengthrange`, `acc0`, `gainprm` and
    /// `biasprm`.
    pub(crate) fn new(lengthrange: [f64; 2], acc0: f64, gain: &[f64; 9], bias: &[f64; 9]) -> Self {
        let force = |prm: &[f64; 9]| {
            if prm[2] < 0.0 {
                prm[3] / max_minval(acc0)
            } else {
                prm[2]
            }
        };
        let l0 = |prm: &[f64; 9]| (lengthrange[1] - lengthrange[0]) / max_minval(prm[1] - prm[0]);
        let inv = |x: f64| 1.0 / max_minval(x);
        let (lmin, lmax, vmax, fvmax) = (gain[4], gain[5], gain[6], gain[8]);
        let p_b = 0.5 * (1.0 + bias[5]);
        MuscleParams {
            lr0: lengthrange[0],
            inv_l0: inv(l0(gain)),
            g_range0: gain[0],
            lmin,
            lmax,
            inv_left: inv(1.0 - 0.5 * (lmin + 1.0)),
            inv_right: inv(0.5 * (1.0 + lmax) - 1.0),
            inv_l0_vmax: inv(l0(gain) * vmax),
            neg_force: -force(gain),
            fvmax,
            inv_y: inv(fvmax - 1.0),
            p_range0: bias[0],
            p_inv_l0: inv(l0(bias)),
            p_b,
            p_inv_b_1: inv(p_b - 1.0),
            p_neg_force_fpmax: -force(bias) * bias[7],
        }
    }

    /// `mju_muscleGain(len, vel, lengthrange, acc0, gainprm)`.
    #[cfg(all(test, feature = "mujoco-3-17"))]
    fn gain(&self, len: f64, vel: f64) -> f64 {
        let l = self.g_range0 + (len - self.lr0) * self.inv_l0;
        self.neg_force
            * force_length(l, self.lmin, self.lmax, self.inv_left, self.inv_right)
            * force_velocity(vel * self.inv_l0_vmax, self.fvmax, self.inv_y)
    }

    /// `mju_muscleBias(len, lengthrange, acc0, biasprm)`.
    #[cfg(all(test, feature = "mujoco-3-17"))]
    fn bias(&self, len: f64) -> f64 {
        let l = self.p_range0 + (len - self.lr0) * self.p_inv_l0;
        muscle_bias(l, self.p_b, self.p_inv_b_1, self.p_neg_force_fpmax)
    }
}

/// `if c { a } else { b }` without a branch (both are computed): which segment of a curve
/// a muscle is on is data that a branch predictor guesses badly over many muscles.
#[inline(always)]
fn select<T>(c: bool, a: T, b: T) -> T {
    std::hint::select_unpredictable(c, a, b)
}

/// `mju_muscleGainLength`: FL at normalised length `l` (0 outside [lmin, lmax]), with
/// 1/(1 − a) and 1/(b − 1).
#[inline(always)]
fn force_length(l: f64, lmin: f64, lmax: f64, inv_left: f64, inv_right: f64) -> f64 {
    let a = 0.5 * (lmin + 1.0);
    let b = 0.5 * (1.0 + lmax);
    let left = l <= 1.0;
    // a < l <= 1 or 1 < l <= b: the segments 1 − x²/2
    let inner = select(left, l > a, l <= b);
    let d = select(
        left,
        select(inner, 1.0 - l, l - lmin),
        select(inner, l - 1.0, lmax - l),
    );
    let x = d * select(left, inv_left, inv_right);
    let half = 0.5 * x * x;
    let fl = select(inner, 1.0 - half, half);
    select(l < lmin || l > lmax, 0.0, fl)
}

/// The force-velocity factor FV at normalised velocity `v` = vel / (L0·vmax), with
/// 1/(fvmax − 1).
#[inline(always)]
fn force_velocity(v: f64, fvmax: f64, inv_y: f64) -> f64 {
    let y = fvmax - 1.0;
    let shortening = v <= 0.0;
    let t = select(shortening, v + 1.0, y - v);
    let q = t * t;
    let fv = select(shortening, q, fvmax - q * inv_y);
    select(v <= -1.0, 0.0, select(v > y, fvmax, fv))
}

/// `mju_muscleBias` at the bias's normalised length `l`, with its `b`, 1/(b − 1) and
/// −force·fpmax.
#[inline(always)]
fn muscle_bias(l: f64, b: f64, inv_b_1: f64, neg_force_fpmax: f64) -> f64 {
    let below_b = l <= b;
    let x = (l - select(below_b, 1.0, b)) * inv_b_1;
    let p = select(
        below_b,
        neg_force_fpmax * 0.5 * x * x,
        neg_force_fpmax * (0.5 + x),
    );
    select(l <= 1.0, 0.0, p)
}

/// [`LANES`] muscles' parameters by field, as [`FastModel::states`] reads them every
/// step (the arithmetic after the moment-row dot products then runs over the lanes in
/// vectors). A muscle without a muscle bias has `p_neg_force_fpmax` 0; one without
/// force limits (−∞, ∞); one whose group `disableactuator` cannot disable `group_bit` 0.
/// Padding lanes repeat the group's last muscle.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct ForceGroup {
    lr0: [f64; LANES],
    inv_l0: [f64; LANES],
    g_range0: [f64; LANES],
    lmin: [f64; LANES],
    lmax: [f64; LANES],
    inv_left: [f64; LANES],
    inv_right: [f64; LANES],
    inv_l0_vmax: [f64; LANES],
    neg_force: [f64; LANES],
    fvmax: [f64; LANES],
    inv_y: [f64; LANES],
    p_range0: [f64; LANES],
    p_inv_l0: [f64; LANES],
    p_b: [f64; LANES],
    p_inv_b_1: [f64; LANES],
    p_neg_force_fpmax: [f64; LANES],
    /// L0 = LCEOPT, actuator length units (the mapping's).
    lce_opt: [f64; LANES],
    /// `forcerange`, or (−∞, ∞) when not limited (the same clip: nothing is below −∞ or
    /// above ∞, NaN included).
    force_lo: [f64; LANES],
    force_hi: [f64; LANES],
    out_adr: [u32; LANES],
    act_adr: [u32; LANES],
    ctrl_adr: [u32; LANES],
    /// `1 << group` for groups 0–30 (those `disableactuator` can disable), else 0.
    group_bit: [c_int; LANES],
}

/// One muscle as the binding's glue reads it from `mjModel`.
pub(crate) struct ReadMuscle {
    pub(crate) params: MuscleParams,
    pub(crate) lce_opt: f64,
    pub(crate) force_lo: f64,
    pub(crate) force_hi: f64,
    pub(crate) out_adr: u32,
    pub(crate) act_adr: u32,
    pub(crate) ctrl_adr: u32,
    pub(crate) group_bit: c_int,
}

impl ForceGroup {
    /// The group of `muscles` (1 to [`LANES`]).
    fn new(muscles: &[ReadMuscle]) -> Self {
        let m = |lane: usize| &muscles[lane.min(muscles.len() - 1)];
        let f = |get: fn(&ReadMuscle) -> f64| std::array::from_fn(|lane| get(m(lane)));
        ForceGroup {
            lr0: f(|m| m.params.lr0),
            inv_l0: f(|m| m.params.inv_l0),
            g_range0: f(|m| m.params.g_range0),
            lmin: f(|m| m.params.lmin),
            lmax: f(|m| m.params.lmax),
            inv_left: f(|m| m.params.inv_left),
            inv_right: f(|m| m.params.inv_right),
            inv_l0_vmax: f(|m| m.params.inv_l0_vmax),
            neg_force: f(|m| m.params.neg_force),
            fvmax: f(|m| m.params.fvmax),
            inv_y: f(|m| m.params.inv_y),
            p_range0: f(|m| m.params.p_range0),
            p_inv_l0: f(|m| m.params.p_inv_l0),
            p_b: f(|m| m.params.p_b),
            p_inv_b_1: f(|m| m.params.p_inv_b_1),
            p_neg_force_fpmax: f(|m| m.params.p_neg_force_fpmax),
            lce_opt: f(|m| m.lce_opt),
            force_lo: f(|m| m.force_lo),
            force_hi: f(|m| m.force_hi),
            out_adr: std::array::from_fn(|lane| m(lane).out_adr),
            act_adr: std::array::from_fn(|lane| m(lane).act_adr),
            ctrl_adr: std::array::from_fn(|lane| m(lane).ctrl_adr),
            group_bit: std::array::from_fn(|lane| m(lane).group_bit),
        }
    }
}

/// Why a model cannot use the position-stage variant.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Refused {
    /// The actuator's name.
    pub actuator: String,
    /// What it has.
    pub problem: &'static str,
}

/// The measured muscles of a model as `mj_fwdVelocity` and `mj_fwdActuation` compute
/// their actuator velocity and force, by groups of [`LANES`] in the order of the ids it
/// was made from.
#[derive(Debug, Clone)]
pub(crate) struct FastModel {
    groups: Vec<ForceGroup>,
}

impl FastModel {
    /// The measured muscles, in [`crate::Instance::measured_ids`] order.
    pub(crate) fn new(muscles: &[ReadMuscle]) -> FastModel {
        FastModel {
            groups: muscles.chunks(LANES).map(ForceGroup::new).collect(),
        }
    }

    /// The energy model's states of the `n` muscles from the `first`-th (a multiple of
    /// [`LANES`]) into `x` and `bad` ([`crate::instance::MuscleStates::states`]), with their actuator
    /// velocity and force worked out as `mj_fwdVelocity` and `mj_fwdActuation` will
    /// compute them (actuation itself enabled: with it disabled MuJoCo 3.17 leaves both
    /// at 0, which the caller gives without calling this). Each state is
    /// [`metab_mujoco_map::MappedMuscle::lane_state`]'s from those values (within
    /// rounding), with the normalised length and FL shared by the force and the state,
    /// FCE = bias − force (the active force, unless `forcerange` clips it) and FPE = −bias
    /// (MuJoCo's passive force).
    ///
    /// # Safety
    /// `first + n` ≤ the number of muscles, `n` ≤ [`LANES`]; `d` must be read from
    /// MuJoCo's data of the model this was read from, past `mj_fwdPosition` (actuator
    /// lengths and moments set).
    #[inline(always)]
    pub(crate) unsafe fn states(
        &self,
        first: usize,
        n: usize,
        d: &StepData,
        x: &mut Lanes,
        bad: &mut [bool; LANES],
    ) {
        // SAFETY: as the caller promises: the groups cover the muscles.
        let g = unsafe { self.groups.get_unchecked(first / LANES) };
        // The moment rows' dot products and the inputs, muscle by muscle (padding lanes
        // keep finite inputs: 0).
        let (mut velocity, mut len, mut act, mut ctrl) =
            ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
        for lane in 0..n.min(LANES) {
            // SAFETY: row `out_adr` of the sparse moment matrix has `moment_rownnz`
            // entries from `moment_rowadr`, with column indices < nv; `out_adr < nout`,
            // `act_adr < na` and `ctrl_adr < nu` (read from the model, as `d` is).
            unsafe {
                let o = g.out_adr[lane] as usize;
                let nnz = (*d.rownnz.add(o)).max(0) as usize;
                let adr = *d.rowadr.add(o) as usize;
                velocity[lane] = dot_sparse(d.moment.add(adr), d.colind.add(adr), d.qvel, nnz);
                len[lane] = *d.length.add(o);
                act[lane] = *d.act.add(g.act_adr[lane] as usize);
                ctrl[lane] = *d.ctrl.add(g.ctrl_adr[lane] as usize);
            }
            bad[lane] = !(ctrl[lane] + act[lane] + len[lane] + velocity[lane]).is_finite();
        }
        // The rest lane by lane, without branches.
        for i in 0..LANES {
            let l = g.g_range0[i] + (len[i] - g.lr0[i]) * g.inv_l0[i];
            let fl = force_length(l, g.lmin[i], g.lmax[i], g.inv_left[i], g.inv_right[i]);
            let l_bias = g.p_range0[i] + (len[i] - g.lr0[i]) * g.p_inv_l0[i];
            let bias = muscle_bias(l_bias, g.p_b[i], g.p_inv_b_1[i], g.p_neg_force_fpmax[i]);
            let fv = force_velocity(velocity[i] * g.inv_l0_vmax[i], g.fvmax[i], g.inv_y[i]);
            let force = g.neg_force[i] * fl * fv * act[i] + bias;
            // mju_clip (no panic on an empty or NaN range, unlike f64::clamp)
            let force = select(
                force < g.force_lo[i],
                g.force_lo[i],
                select(force > g.force_hi[i], g.force_hi[i], force),
            );
            // A disabled group: the force is 0 (mj_actuatorDisabled).
            let force = select(d.disableactuator & g.group_bit[i] != 0, 0.0, force);
            x.stim[i] = ctrl[i].clamp(0.0, 1.0);
            x.act[i] = act[i].clamp(0.0, 1.0);
            x.lce[i] = l * g.lce_opt[i];
            x.lce_opt[i] = g.lce_opt[i];
            x.vce[i] = velocity[i];
            x.fce[i] = (bias - force).max(0.0);
            x.fiso[i] = fl.clamp(0.0, 1.0);
            x.fpe[i] = (-bias).max(0.0);
        }
    }
}

/// `mju_dotSparse(moment, qvel, nnz, colind)`: four partial sums, added as
/// (s0 + s2) + (s1 + s3), then the rest in order (MuJoCo's own order without AVX; the
/// same sums in vector lanes with it).
///
/// # Safety
/// `moment` and `colind` must hold `nnz` values, and `qvel` an entry for every index
/// in `colind`.
#[inline(always)]
unsafe fn dot_sparse(
    moment: *const f64,
    colind: *const c_int,
    qvel: *const f64,
    nnz: usize,
) -> f64 {
    // SAFETY: as the caller promises.
    unsafe {
        let q = |j: usize| *qvel.add(*colind.add(j) as usize);
        let mut j = 0;
        #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
        let mut velocity = {
            use std::arch::x86_64::*;
            let mut sum = _mm256_setzero_pd();
            while j + 4 <= nnz {
                let qv = _mm256_set_pd(q(j + 3), q(j + 2), q(j + 1), q(j));
                sum = _mm256_add_pd(sum, _mm256_mul_pd(_mm256_loadu_pd(moment.add(j)), qv));
                j += 4;
            }
            // [s0 + s2, s1 + s3], then their sum
            let pair = _mm_add_pd(_mm256_castpd256_pd128(sum), _mm256_extractf128_pd(sum, 1));
            _mm_cvtsd_f64(pair) + _mm_cvtsd_f64(_mm_unpackhi_pd(pair, pair))
        };
        #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
        let mut velocity = {
            let (mut s0, mut s1, mut s2, mut s3) = (0.0, 0.0, 0.0, 0.0);
            while j + 4 <= nnz {
                s0 += *moment.add(j) * q(j);
                s1 += *moment.add(j + 1) * q(j + 1);
                s2 += *moment.add(j + 2) * q(j + 2);
                s3 += *moment.add(j + 3) * q(j + 3);
                j += 4;
            }
            (s0 + s2) + (s1 + s3)
        };
        while j < nnz {
            velocity += *moment.add(j) * q(j);
            j += 1;
        }
        velocity
    }
}

/// The `mjData` arrays [`FastModel::states`] reads, and the model's
/// `opt.disableactuator`, read once per step (by the binding's glue).
pub(crate) struct StepData {
    pub(crate) rownnz: *const c_int,
    pub(crate) rowadr: *const c_int,
    pub(crate) colind: *const c_int,
    pub(crate) moment: *const f64,
    pub(crate) qvel: *const f64,
    pub(crate) length: *const f64,
    pub(crate) act: *const f64,
    pub(crate) ctrl: *const f64,
    pub(crate) disableactuator: c_int,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The curves give MuJoCo's own `mju_muscleGain`/`mju_muscleBias` values (within
    /// rounding), over
    /// lengths and velocities across every branch, for default and odd parameters.
    #[test]
    #[cfg(feature = "mujoco-3-17")]
    fn gain_and_bias_are_mujocos() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let default = [0.75, 1.05, -1.0, 200.0, 0.5, 1.6, 1.5, 1.3, 1.2];
        let odd = [0.6, 1.2, 80.0, 1.0, 0.3, 1.9, 4.0, 0.7, 1.6];
        for (gain, bias, lr, acc0) in [
            (default, default, [0.1, 0.13], 35.0),
            (odd, odd, [-0.2, 0.05], 0.0),
            (default, odd, [0.3, 0.31], 1e3),
            (
                [0.75, 1.05, -1.0, 200.0, 0.5, 1.6, 1.5, 1.3, 1.0],
                default,
                [0.0, 1.0],
                2.0,
            ),
        ] {
            let c = MuscleParams::new(lr, acc0, &gain, &bias);
            for _ in 0..20_000 {
                let len = lr[0] + (lr[1] - lr[0]) * (4.0 * uniform() - 1.5);
                let vel = (lr[1] - lr[0]) * 20.0 * (uniform() - 0.5);
                // SAFETY: plain functions of numbers and 2- and 9-value arrays (linked
                // from libmujoco.so.3.17.0 in the test binary).
                let (g, b) = unsafe {
                    (
                        mujoco_rs::mujoco_c::mju_muscleGain(len, vel, &lr, acc0, &gain),
                        mujoco_rs::mujoco_c::mju_muscleBias(len, &lr, acc0, &bias),
                    )
                };
                // Reciprocals for divisions: a few ulps of the force scale apart.
                let scale = c.neg_force.abs().max(c.p_neg_force_fpmax.abs()) * 4.0;
                let gain = c.gain(len, vel);
                let bias = c.bias(len);
                assert!(
                    (gain - g).abs() <= 1e-14 * scale,
                    "gain {len} {vel}: {gain} {g}"
                );
                assert!((bias - b).abs() <= 1e-14 * scale, "bias {len}: {bias} {b}");
            }
        }
    }

    /// The dot product is mju_dotSparse's: four partial sums (s0 + s2) + (s1 + s3), then
    /// the rest in order, for every length up to 13 (the AVX lanes and the scalar code
    /// give the same bits).
    #[test]
    fn dot_sparse_is_mujocos_order() {
        let qvel: Vec<f64> = (0..9).map(|i| 0.1 + (i as f64).sin() * 3.7).collect();
        for nnz in 0..14 {
            let moment: Vec<f64> = (0..nnz).map(|j| (j as f64 * 1.3).cos() / 7.0).collect();
            let colind: Vec<c_int> = (0..nnz).map(|j| ((j * 5 + 2) % 9) as c_int).collect();
            let p = |j: usize| moment[j] * qvel[colind[j] as usize];
            let mut s = [0.0; 4];
            let full = nnz / 4 * 4;
            for j in 0..full {
                s[j % 4] += p(j);
            }
            let mut want = (s[0] + s[2]) + (s[1] + s[3]);
            for j in full..nnz {
                want += p(j);
            }
            // SAFETY: `nnz` values each, indices < 9 = qvel.len().
            let got = unsafe { dot_sparse(moment.as_ptr(), colind.as_ptr(), qvel.as_ptr(), nnz) };
            assert_eq!(got.to_bits(), want.to_bits(), "nnz {nnz}");
        }
    }
}
