//! The position-stage variant `metab.energy.fast`: MuJoCo computes position-stage
//! sensors before the velocity stage and before `mj_fwdActuation`, and runs nothing
//! extra for them (an acceleration-stage plugin sensor makes `mj_sensorAcc` run
//! `mj_rnePostConstraint` first, which costs more than the energy model on MyoSuite's
//! models). So this variant works out each muscle's actuator velocity (moment · qvel)
//! and force (MuJoCo's own `mju_muscleGain`·act + `mju_muscleBias`, clamped to
//! `forcerange`; 0 when the actuator's group is disabled; both 0 when actuation is
//! disabled, as MuJoCo 3.17 leaves them) as `mj_fwdVelocity` and `mj_fwdActuation` will.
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

use metab_energy::MuscleState;
use mujoco_rs::mujoco_c as mj;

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

/// The per-muscle part of `mju_muscleGain` and `mju_muscleBias` of MuJoCo 3.17
/// (`engine_util_misc.c`) for one actuator, with everything that depends only on the
/// parameters worked out once: each division by a parameter is a multiplication by its
/// reciprocal, and FL's two halves each use one reciprocal (a − lmin = 1 − a and
/// b − 1 = lmax − b up to rounding), so the values are within a few ulps of MuJoCo's,
/// not the same bits (`gain_and_bias_are_mujocos` checks them against MuJoCo's own).
/// The curves' segments are chosen without branches ([`select`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MuscleCurves {
    lr0: f64,
    /// 1 / mjMAX(mjMINVAL, L0)
    inv_l0: f64,
    g_range0: f64,
    lmin: f64,
    lmax: f64,
    /// (lmin + 1)/2 and (1 + lmax)/2
    a: f64,
    b: f64,
    /// 1 / mjMAX(mjMINVAL, 1 − a) and 1 / mjMAX(mjMINVAL, b − 1)
    inv_left: f64,
    inv_right: f64,
    /// 1 / mjMAX(mjMINVAL, L0·vmax)
    inv_l0_vmax: f64,
    /// −force (scaled by acc0 when negative)
    neg_force: f64,
    /// −force·fpmax of the bias parameters
    p_neg_force_fpmax: f64,
}

/// The force-velocity curve's parameters (`fvmax`), shared by the muscles that have the
/// same.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct VelocityShape {
    fvmax: f64,
    /// fvmax − 1 and 1 / mjMAX(mjMINVAL, fvmax − 1)
    y: f64,
    inv_y: f64,
}

/// The bias's own length parameters, for a muscle whose bias parameters are not its
/// gain's (else the gain's are used: a `<muscle>`'s compiler copies them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BiasShape {
    p_range0: f64,
    /// 1 / mjMAX(mjMINVAL, L0 of the bias parameters)
    p_inv_l0: f64,
    /// (1 + lmax)/2 of the bias parameters and 1 / mjMAX(mjMINVAL, that − 1)
    p_b: f64,
    p_inv_b_1: f64,
}

/// One actuator's curves from its `lengthrange`, `acc0`, `gainprm` and `biasprm`; the
/// flag says whether its bias parameters are its gain's.
pub(crate) fn curves(
    lengthrange: [f64; 2],
    acc0: f64,
    gain: &[f64; 9],
    bias: &[f64; 9],
) -> (MuscleCurves, VelocityShape, BiasShape, bool) {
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
    let a = 0.5 * (lmin + 1.0);
    let b = 0.5 * (1.0 + lmax);
    let y = fvmax - 1.0;
    let p_b = 0.5 * (1.0 + bias[5]);
    let curves = MuscleCurves {
        lr0: lengthrange[0],
        inv_l0: inv(l0(gain)),
        g_range0: gain[0],
        lmin,
        lmax,
        a,
        b,
        inv_left: inv(1.0 - a),
        inv_right: inv(b - 1.0),
        inv_l0_vmax: inv(l0(gain) * vmax),
        neg_force: -force(gain),
        p_neg_force_fpmax: -force(bias) * bias[7],
    };
    let velocity = VelocityShape {
        fvmax,
        y,
        inv_y: inv(y),
    };
    let bias_shape = BiasShape {
        p_range0: bias[0],
        p_inv_l0: inv(l0(bias)),
        p_b,
        p_inv_b_1: inv(p_b - 1.0),
    };
    (curves, velocity, bias_shape, gain == bias)
}

impl MuscleCurves {
    /// The gain's normalised fibre length L at an actuator length.
    #[inline(always)]
    fn length(&self, len: f64) -> f64 {
        self.g_range0 + (len - self.lr0) * self.inv_l0
    }

    /// `mju_muscleGainLength`: FL at normalised length `l` (0 outside [lmin, lmax]).
    #[inline(always)]
    fn force_length(&self, l: f64) -> f64 {
        let left = l <= 1.0;
        // a < l <= 1 or 1 < l <= b: the segments 1 − x²/2
        let inner = select(left, l > self.a, l <= self.b);
        let d = select(
            left,
            select(inner, 1.0 - l, l - self.lmin),
            select(inner, l - 1.0, self.lmax - l),
        );
        let x = d * select(left, self.inv_left, self.inv_right);
        let half = 0.5 * x * x;
        let fl = select(inner, 1.0 - half, half);
        if l < self.lmin || l > self.lmax {
            0.0
        } else {
            fl
        }
    }

    /// `mju_muscleGain(len, vel, lengthrange, acc0, gainprm)`.
    #[cfg(test)]
    fn gain(&self, v: &VelocityShape, len: f64, vel: f64) -> f64 {
        self.neg_force
            * self.force_length(self.length(len))
            * v.force_velocity(vel * self.inv_l0_vmax)
    }

    /// `mju_muscleBias(len, lengthrange, acc0, biasprm)` (`same`: the bias parameters
    /// are the gain's).
    #[cfg(test)]
    fn bias(&self, p: &BiasShape, same: bool, len: f64) -> f64 {
        if same {
            muscle_bias(
                self.length(len),
                self.b,
                self.inv_right,
                self.p_neg_force_fpmax,
            )
        } else {
            let l = p.p_range0 + (len - self.lr0) * p.p_inv_l0;
            muscle_bias(l, p.p_b, p.p_inv_b_1, self.p_neg_force_fpmax)
        }
    }
}

impl VelocityShape {
    /// The force-velocity factor FV at normalised velocity `v` = vel / (L0·vmax).
    #[inline(always)]
    fn force_velocity(&self, v: f64) -> f64 {
        let shortening = v <= 0.0;
        let t = select(shortening, v + 1.0, self.y - v);
        let q = t * t;
        let fv = select(shortening, q, self.fvmax - q * self.inv_y);
        if v <= -1.0 {
            0.0
        } else if v > self.y {
            self.fvmax
        } else {
            fv
        }
    }
}

/// `if c { a } else { b }` without a branch (both are computed): which segment of a curve
/// a muscle is on is data that a branch predictor guesses badly over many muscles.
#[inline(always)]
fn select<T>(c: bool, a: T, b: T) -> T {
    std::hint::select_unpredictable(c, a, b)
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
    if l <= 1.0 {
        0.0
    } else {
        p
    }
}

/// One measured muscle as `mj_fwdActuation` computes its force: what every step reads,
/// in two cache lines (what few muscles need is in [`FastModel::extras`]).
#[derive(Debug, Clone)]
#[repr(C, align(64))]
struct ForceModel {
    curves: MuscleCurves,
    /// L0 = LCEOPT, actuator length units (the mapping's).
    lce_opt: f64,
    ctrl_adr: u32,
    out_adr: u32,
    act_adr: u32,
    /// Index of its force-velocity shape in [`FastModel::velocity_shapes`].
    velocity_shape: u16,
    /// Its group if `disableactuator` can disable it (0–30), else [`NO_GROUP`].
    group: u8,
    /// [`MUSCLE_BIAS`], [`SAME_BIAS`], [`LIMITED`].
    flags: u8,
}

/// [`ForceModel::group`] of an actuator whose group `disableactuator` cannot disable.
const NO_GROUP: u8 = u8::MAX;
/// It has a muscle bias (else none).
const MUSCLE_BIAS: u8 = 1;
/// Its bias parameters are its gain's (else its [`BiasShape`] is in [`Extra`]).
const SAME_BIAS: u8 = 2;
/// Its force is clipped to `forcerange` ([`Extra`]).
const LIMITED: u8 = 4;

/// What a muscle without [`SAME_BIAS`] or with [`LIMITED`] needs besides its
/// [`ForceModel`].
#[derive(Debug, Clone, Copy)]
struct Extra {
    bias: BiasShape,
    force_lo: f64,
    force_hi: f64,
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
/// their actuator velocity and force.
#[derive(Debug, Clone)]
pub(crate) struct FastModel {
    /// In the order of the ids it was made from.
    forces: Vec<ForceModel>,
    /// The same order: read only for muscles whose flags ask.
    extras: Vec<Extra>,
    /// The distinct force-velocity shapes.
    velocity_shapes: Vec<VelocityShape>,
}

fn to_u32(i: c_int) -> u32 {
    u32::try_from(i).unwrap_or(0)
}

impl FastModel {
    /// Reads actuators `ids` (measured muscles; `names` by actuator id) of `m`.
    ///
    /// # Safety
    /// `m` must be a valid compiled `mjModel`, every id `< nactuator` and `names` have
    /// `nactuator` entries.
    pub(crate) unsafe fn new(
        m: *const mj::mjModel,
        ids: &[usize],
        names: &[String],
    ) -> Result<FastModel, Refused> {
        let mut fast = FastModel {
            forces: Vec::with_capacity(ids.len()),
            extras: Vec::with_capacity(ids.len()),
            velocity_shapes: Vec::new(),
        };
        for &i in ids {
            // SAFETY: as the caller promises.
            let (mut force, extra, shape) = unsafe { read(m, i, &names[i])? };
            let k = match fast.velocity_shapes.iter().position(|s| *s == shape) {
                Some(k) => k,
                None => {
                    fast.velocity_shapes.push(shape);
                    fast.velocity_shapes.len() - 1
                }
            };
            force.velocity_shape = u16::try_from(k).map_err(|_| Refused {
                actuator: names[i].clone(),
                problem: "has more than 65536 distinct fvmax values before it",
            })?;
            fast.forces.push(force);
            fast.extras.push(extra);
        }
        Ok(fast)
    }

    /// The energy model's state of the `k`-th muscle (`None` when an input is not
    /// finite), with its actuator velocity and force worked out as `mj_fwdVelocity` and
    /// `mj_fwdActuation` will compute them (actuation itself enabled: with it disabled
    /// MuJoCo 3.17 leaves both at 0, which the caller gives without calling this). The
    /// state is [`metab_mujoco_map::MappedMuscle::lane_state`]'s from those values
    /// (within rounding), with the normalised length and FL shared by the force and the
    /// state, and FCE = bias − force (the active force, unless `forcerange` clips it).
    ///
    /// # Safety
    /// `k` < the number of muscles; `d` must be read from MuJoCo's data of the model
    /// this was read from, past `mj_fwdPosition` (actuator lengths and moments set).
    #[inline(always)]
    pub(crate) unsafe fn state(&self, k: usize, d: &StepData) -> Option<MuscleState> {
        // SAFETY: as the caller promises: `k` < forces.len() = extras.len(), and
        // `velocity_shape` is an index of `velocity_shapes` (set by `new`).
        let (f, v) = unsafe {
            let f = self.forces.get_unchecked(k);
            (
                f,
                self.velocity_shapes
                    .get_unchecked(usize::from(f.velocity_shape)),
            )
        };
        // SAFETY: as the caller promises: row `out_adr` of the sparse moment matrix has
        // `moment_rownnz` entries from `moment_rowadr`, with column indices < nv;
        // `out_adr < nout`, `act_adr < na` and `ctrl_adr < nu` (read from the model).
        let (velocity, len, act, ctrl) = unsafe {
            let o = f.out_adr as usize;
            let nnz = (*d.rownnz.add(o)).max(0) as usize;
            let adr = *d.rowadr.add(o) as usize;
            (
                dot_sparse(d.moment.add(adr), d.colind.add(adr), d.qvel, nnz),
                *d.length.add(o),
                *d.act.add(f.act_adr as usize),
                *d.ctrl.add(f.ctrl_adr as usize),
            )
        };
        if !(ctrl + act + len + velocity).is_finite() {
            return None;
        }
        let c = &f.curves;
        let l = c.length(len);
        let fl = c.force_length(l);
        // SAFETY: `k` < extras.len(), as above.
        let extra = || unsafe { self.extras.get_unchecked(k) };
        let bias = if f.flags & MUSCLE_BIAS == 0 {
            0.0
        } else if f.flags & SAME_BIAS != 0 {
            muscle_bias(l, c.b, c.inv_right, c.p_neg_force_fpmax)
        } else {
            let p = &extra().bias;
            let l = p.p_range0 + (len - c.lr0) * p.p_inv_l0;
            muscle_bias(l, p.p_b, p.p_inv_b_1, c.p_neg_force_fpmax)
        };
        // A disabled group: the force is 0 (mj_actuatorDisabled).
        let force = if f.group != NO_GROUP && (d.disableactuator >> f.group) & 1 != 0 {
            0.0
        } else {
            let force = c.neg_force * fl * v.force_velocity(velocity * c.inv_l0_vmax) * act + bias;
            if f.flags & LIMITED == 0 {
                force
            } else {
                // mju_clip (no panic on an empty or NaN range, unlike f64::clamp)
                let e = extra();
                if force < e.force_lo {
                    e.force_lo
                } else if force > e.force_hi {
                    e.force_hi
                } else {
                    force
                }
            }
        };
        Some(MuscleState {
            stim: ctrl.clamp(0.0, 1.0),
            act: act.clamp(0.0, 1.0),
            lce: l * f.lce_opt,
            lce_opt: f.lce_opt,
            vce: velocity,
            fce: (bias - force).max(0.0),
            fiso: fl.clamp(0.0, 1.0),
        })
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

/// Reads actuator `i` (a measured muscle named `name`) of `m`, and its force-velocity
/// shape (its index is left 0).
///
/// # Safety
/// `m` must be a valid compiled `mjModel` and `i < nactuator`.
unsafe fn read(
    m: *const mj::mjModel,
    i: usize,
    name: &str,
) -> Result<(ForceModel, Extra, VelocityShape), Refused> {
    // SAFETY: as the caller promises: the per-actuator arrays have `nactuator` rows
    // (gainprm/biasprm 10 wide, forcerange 2), the per-output ones (lengthrange 2,
    // acc0 1) `nout` rows with `outadr < nout`, the tendon ones `ntendon` rows with
    // `trnid[2i] < ntendon` for a tendon transmission.
    unsafe {
        let model = &*m;
        let refuse = |problem| Refused {
            actuator: name.to_string(),
            problem,
        };
        if *model.actuator_actearly.add(i) {
            return Err(refuse(
                "has actearly=\"true\" (its force uses the next activation)",
            ));
        }
        if *model.actuator_trntype.add(i) == mj::mjtTrn::mjTRN_TENDON as c_int {
            let tendon = usize::try_from(*model.actuator_trnid.add(2 * i)).unwrap_or(0);
            if *model.tendon_actfrclimited.add(tendon) {
                return Err(refuse(
                    "is on a tendon with actuatorfrcrange (the force is scaled by all \
                     actuators on it)",
                ));
            }
        }
        let out_adr = to_u32(*model.actuator_outadr.add(i));
        let prm = |p: *const f64| {
            let mut a = [0.0; 9];
            a.copy_from_slice(std::slice::from_raw_parts(p.add(i * 10), 9));
            a
        };
        let lr =
            std::slice::from_raw_parts(model.actuator_lengthrange.add(2 * out_adr as usize), 2);
        let fr = std::slice::from_raw_parts(model.actuator_forcerange.add(2 * i), 2);
        let limited = *model.actuator_forcelimited.add(i);
        let group = *model.actuator_group.add(i);
        let gain = prm(model.actuator_gainprm);
        let (curves, velocity, bias_shape, same_bias) = curves(
            [lr[0], lr[1]],
            *model.actuator_acc0.add(out_adr as usize),
            &gain,
            &prm(model.actuator_biasprm),
        );
        let muscle_bias = *model.actuator_biastype.add(i) == mj::mjtBias::mjBIAS_MUSCLE as c_int;
        let force = ForceModel {
            curves,
            lce_opt: (lr[1] - lr[0]) / (gain[1] - gain[0]),
            ctrl_adr: to_u32(*model.actuator_ctrladr.add(i)),
            out_adr,
            act_adr: to_u32(*model.actuator_actadr.add(i) + *model.actuator_actnum.add(i) - 1),
            velocity_shape: 0,
            group: u8::try_from(group)
                .ok()
                .filter(|g| *g <= 30)
                .unwrap_or(NO_GROUP),
            flags: u8::from(muscle_bias) * MUSCLE_BIAS
                + u8::from(same_bias) * SAME_BIAS
                + u8::from(limited) * LIMITED,
        };
        let extra = Extra {
            bias: bias_shape,
            force_lo: fr[0],
            force_hi: fr[1],
        };
        Ok((force, extra, velocity))
    }
}

/// The `mjData` arrays [`FastModel::state`] reads, and the model's
/// `opt.disableactuator`, read once per step.
pub(crate) struct StepData {
    rownnz: *const c_int,
    rowadr: *const c_int,
    colind: *const c_int,
    moment: *const f64,
    qvel: *const f64,
    length: *const f64,
    act: *const f64,
    ctrl: *const f64,
    disableactuator: c_int,
}

impl StepData {
    /// # Safety
    /// `m` and `d` must be valid, and stay so (their arrays unmoved) while this is used.
    pub(crate) unsafe fn new(m: *const mj::mjModel, d: *const mj::mjData) -> Self {
        // SAFETY: as the caller promises.
        unsafe {
            let d = &*d;
            StepData {
                rownnz: d.moment_rownnz,
                rowadr: d.moment_rowadr,
                colind: d.moment_colind,
                moment: d.actuator_moment,
                qvel: d.qvel,
                length: d.actuator_length,
                act: d.act,
                ctrl: d.ctrl,
                disableactuator: (*m).opt.disableactuator,
            }
        }
    }
}

/// Whether actuation is disabled (`mjDSBL_ACTUATION`): MuJoCo 3.17 then leaves
/// `actuator_velocity` and `actuator_force` at 0.
pub(crate) fn actuation_disabled(model: &mj::mjModel) -> bool {
    model.opt.disableflags & mj::mjtDisableBit::mjDSBL_ACTUATION as c_int != 0
}

/// Whether sleeping is enabled (then a sleeping actuator's force is 0, which this
/// variant does not reproduce).
///
/// # Safety
/// `m` must be a valid `mjModel`.
pub(crate) unsafe fn sleep_enabled(m: *const mj::mjModel) -> bool {
    // SAFETY: as the caller promises.
    unsafe { (*m).opt.enableflags & mj::mjtEnableBit::mjENBL_SLEEP as c_int != 0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The curves give MuJoCo's own `mju_muscleGain`/`mju_muscleBias` values (within
    /// rounding), over
    /// lengths and velocities across every branch, for default and odd parameters.
    #[test]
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
            let (c, v, p, same) = curves(lr, acc0, &gain, &bias);
            for _ in 0..20_000 {
                let len = lr[0] + (lr[1] - lr[0]) * (4.0 * uniform() - 1.5);
                let vel = (lr[1] - lr[0]) * 20.0 * (uniform() - 0.5);
                // SAFETY: plain functions of numbers and 2- and 9-value arrays.
                let (g, b) = unsafe {
                    (
                        mj::mju_muscleGain(len, vel, &lr, acc0, &gain),
                        mj::mju_muscleBias(len, &lr, acc0, &bias),
                    )
                };
                // Reciprocals for divisions: a few ulps of the force scale apart.
                let scale = c.neg_force.abs().max(c.p_neg_force_fpmax.abs()) * 4.0;
                let gain = c.gain(&v, len, vel);
                let bias = c.bias(&p, same, len);
                assert!(
                    (gain - g).abs() <= 1e-14 * scale,
                    "gain {len} {vel}: {gain} {g}"
                );
                assert!((bias - b).abs() <= 1e-14 * scale, "bias {len}: {bias} {b}");
            }
        }
    }
}
