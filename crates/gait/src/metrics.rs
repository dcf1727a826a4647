//! Gait metrics of one simulated step, for comparison with human walking.
//!
//! The simulated run is one step, right heel strike → left heel strike: half a gait cycle.
//! The gait is assumed bilaterally symmetric (as UMB03 does), so the right leg's full cycle
//! is the step followed by its mirror: the right leg over the step is 0–50 % of its cycle,
//! and the left leg over the step, half a cycle ahead, is the right leg's 50–100 %
//! ([`right_leg_cycle`]). Angles use the gait2d signs of Winter's data in
//! [`crate::winter`]: hip + flexion, knee + hyperextension (flexion negative), ankle +
//! dorsiflexion.
//!
//! [`gait_metrics`] measures, from a recorded [`Trajectory`]:
//! * step duration, cadence, **step length** (the biomechanists' one: the forward distance
//!   from where the right heel struck, at the step's start, to where the left heel strikes,
//!   at its end; with feet that do not slip, one step of a periodic gait moves the centre of
//!   mass as far) and the centre of mass's travel over the step;
//! * **double support**: the time in the step both feet are loaded, i.e. each foot's summed
//!   heel + toe vertical ground force is at least [`LOADED_FOOT_BW`] of body weight;
//! * peak angles over the cycle and the Pearson correlation and RMS difference with Winter's
//!   mean at the same percent of the cycle;
//! * the **vertical ground reaction force** of the right foot over its stance (the
//!   longest cyclic run of loaded samples, [`LOADED_FOOT_BW`]): first peak =
//!   maximum over the first half of stance, second peak = maximum over the second half,
//!   mid-stance minimum = minimum between the two peaks, in body weights;
//! * per muscle group (right leg over the full cycle), the peak ACT, where it lies in the
//!   cycle, and the share of the group's ACT integral inside Perry's EMG bursts
//!   ([`crate::emg::cycle_bursts`]); whether the peak lies inside a burst or within
//!   [`NEAR_WINDOW_PCT`] % of the cycle of one.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::emg::cycle_bursts;
use crate::error::GaitError;
use crate::model::GaitModel;
use crate::names::{Side, MUSCLE_GROUPS, NQ, Q_LEFT, Q_RIGHT};
use crate::physics::{PhysicsModel, PlanarBody};
use crate::planar::{whole_body_com, GRAVITY};
use crate::simulate::{Outcome, Trajectory};
use crate::winter::WinterGait;

mod text;

/// A foot is loaded when its vertical ground force (heel + toe) is at least this fraction
/// of body weight (5 %: for double support and for the stance of the GRF peaks).
pub const LOADED_FOOT_BW: f64 = 0.05;

/// A muscle group's ACT peak counts as "near" its EMG window when it lies within this many
/// percent of the gait cycle of it (cyclic distance).
pub const NEAR_WINDOW_PCT: f64 = 10.0;

/// Why the gait metrics cannot be measured.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum MetricsError {
    /// The outcome holds no trajectory (simulate with [`crate::SimOptions::record`]).
    #[error("no trajectory recorded: the gait metrics need one")]
    NoTrajectory,
    /// The run stopped before the step's end (a fall).
    #[error(
        "the run ({simulated_s} s) ended before its step ({step_s} s): no full step to measure"
    )]
    IncompleteStep {
        /// Simulated time, s.
        simulated_s: f64,
        /// Step duration, s.
        step_s: f64,
    },
    /// Too few samples in the step.
    #[error("the step has {0} recorded samples; at least 4 are needed")]
    TooFewSamples(usize),
    /// A trajectory channel is shorter than its time axis.
    #[error("the trajectory's {0} has fewer samples than its time axis")]
    MissingChannel(&'static str),
    /// Loading the reference data or evaluating the model failed.
    #[error(transparent)]
    Gait(#[from] GaitError),
}

/// Pearson's correlation and the RMS difference of one joint angle with Winter's mean.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointFit {
    /// Pearson correlation coefficient (NaN, JSON `null`, if either curve is constant).
    pub r: f64,
    /// RMS difference, degrees.
    pub rms_deg: f64,
}

/// [`JointFit`] of hip, knee and ankle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WinterFit {
    /// Hip flexion.
    pub hip: JointFit,
    /// Knee angle.
    pub knee: JointFit,
    /// Ankle angle.
    pub ankle: JointFit,
}

/// The peaks of the vertical ground reaction force of one foot over its stance
/// ([`vertical_grf_peaks`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GrfPeaks {
    /// Maximum over the first half of stance, body weights.
    pub first_peak_bw: f64,
    /// Minimum between the two peaks, body weights.
    pub midstance_min_bw: f64,
    /// Maximum over the second half of stance, body weights.
    pub second_peak_bw: f64,
    /// Where the first peak lies, % of the cycle after the stance's start.
    pub first_peak_after_strike_pct: f64,
    /// Where the second peak lies, % of the cycle after the stance's start.
    pub second_peak_after_strike_pct: f64,
    /// Where the stance starts (heel strike), % of the cycle.
    pub stance_start_pct: f64,
    /// Length of the stance, % of the cycle.
    pub stance_pct: f64,
}

/// One muscle group's activity over the gait cycle against Perry's EMG bursts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupActivity {
    /// Group name ([`MUSCLE_GROUPS`]).
    pub group: String,
    /// Peak active state ACT.
    pub peak_act: f64,
    /// Where the peak lies, % of the gait cycle (the first sample at the peak).
    pub peak_at_pct: f64,
    /// Share of the group's ACT integral over the cycle that lies inside its EMG bursts
    /// (`None` if the integral is 0).
    pub share_in_emg_window: Option<f64>,
    /// Perry's bursts, `[on, off]` % of the gait cycle.
    pub emg_windows_pct: Vec<[f64; 2]>,
    /// Whether the peak lies inside a burst.
    pub peak_in_window: bool,
    /// Whether the peak lies inside a burst or within [`NEAR_WINDOW_PCT`] % of the cycle
    /// of one.
    pub peak_near_window: bool,
}

/// The gait metrics of one step ([`gait_metrics`]; definitions in the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaitMetrics {
    /// Step duration (right heel strike → left heel strike), s.
    pub step_duration_s: f64,
    /// Step length: the left heel at the step's end (its strike) minus the right heel at
    /// the step's start (its strike), forward, m.
    pub step_length_m: f64,
    /// Forward travel of the whole-body centre of mass over the step, m.
    pub com_distance_m: f64,
    /// Cadence, `60 / step_duration_s`, steps per minute.
    pub cadence_steps_per_min: f64,
    /// Time in the step with both feet loaded ([`LOADED_FOOT_BW`]), s.
    pub double_support_s: f64,
    /// Peak knee flexion in swing, degrees, **flexion positive** (as gait tables quote it):
    /// minus the minimum gait2d knee angle over 50–100 % of the cycle, the swing half.
    pub swing_knee_peak_deg: f64,
    /// Peak hip flexion (maximum hip angle over the cycle), degrees.
    pub hip_flexion_peak_deg: f64,
    /// Peak hip extension (minimum hip angle over the cycle; extension is negative),
    /// degrees.
    pub hip_extension_peak_deg: f64,
    /// Peak ankle plantarflexion (minimum ankle angle over the cycle; plantarflexion is
    /// negative), degrees.
    pub ankle_plantarflexion_peak_deg: f64,
    /// Correlation and RMS difference with Winter's mean angles.
    pub winter: WinterFit,
    /// Vertical GRF of the right foot over its stance ([`vertical_grf_peaks`] at
    /// [`LOADED_FOOT_BW`]; `None`: the foot is never loaded for three samples in a row).
    pub grf: Option<GrfPeaks>,
    /// The eight muscle groups, right leg over the full cycle, [`MUSCLE_GROUPS`] order.
    pub muscle_groups: Vec<GroupActivity>,
    /// Recorded samples of the step the metrics are computed from.
    pub samples: usize,
}

/// A per-side value over the first step as one gait cycle of the right leg: the samples
/// with `time < step_s`, right side at `50·t/T` % of the cycle, then left side at
/// `50 + 50·t/T` % (bilateral symmetry). Returns (percent, value).
pub fn right_leg_cycle(
    time: &[f64],
    step_s: f64,
    value: impl Fn(usize, Side) -> f64,
) -> (Vec<f64>, Vec<f64>) {
    let mut pct = Vec::new();
    let mut v = Vec::new();
    for (side, offset) in [(Side::Right, 0.0), (Side::Left, 50.0)] {
        for (k, &t) in time.iter().enumerate().filter(|(_, &t)| t < step_s) {
            pct.push(offset + 50.0 * t / step_s);
            v.push(value(k, side));
        }
    }
    (pct, v)
}

/// First qpos index of a side's leg (hip; knee and ankle follow).
fn leg(side: Side) -> usize {
    match side {
        Side::Right => Q_RIGHT,
        Side::Left => Q_LEFT,
    }
}

/// Hip, knee and ankle angles (rad) of a trajectory's first step as one right-leg cycle
/// ([`right_leg_cycle`]): (percent, `[hip, knee, ankle]`).
///
/// # Errors
/// [`MetricsError::MissingChannel`] if `qpos` is shorter than `time`.
pub fn joint_cycles(
    tr: &Trajectory,
    step_s: f64,
) -> Result<(Vec<f64>, [Vec<f64>; 3]), MetricsError> {
    if tr.qpos.len() < tr.time.len() {
        return Err(MetricsError::MissingChannel("qpos"));
    }
    let mut pct = Vec::new();
    let angles = std::array::from_fn(|j| {
        let (p, a) = right_leg_cycle(&tr.time, step_s, |k, s| tr.qpos[k][leg(s) + j]);
        pct = p;
        a
    });
    Ok((pct, angles))
}

/// Winter's mean hip, knee and ankle angles (rad) at each `pct` of the cycle.
pub fn winter_angles(w: &WinterGait, pct: &[f64]) -> [Vec<f64>; 3] {
    std::array::from_fn(|j| pct.iter().map(|&p| w.right_leg(p)[j]).collect())
}

/// Pearson correlation coefficient of the first `min(len)` pairs (NaN if either is
/// constant or empty).
pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len()) as f64;
    let ma = a.iter().sum::<f64>() / n;
    let mb = b.iter().sum::<f64>() / n;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    sab / (saa * sbb).sqrt()
}

/// Mean of `(a − b)²` over the first `min(len)` pairs (NaN if empty).
pub fn mean_squared_difference(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / n as f64
}

/// Correlation and RMS difference of `angles` (rad, hip/knee/ankle at `pct` % of the
/// cycle) with Winter's mean.
pub fn winter_fit(w: &WinterGait, pct: &[f64], angles: &[Vec<f64>; 3]) -> WinterFit {
    let reference = winter_angles(w, pct);
    let fit = |j: usize| JointFit {
        r: pearson(&angles[j], &reference[j]),
        rms_deg: mean_squared_difference(&angles[j], &reference[j])
            .sqrt()
            .to_degrees(),
    };
    WinterFit {
        hip: fit(0),
        knee: fit(1),
        ankle: fit(2),
    }
}

/// Time with both feet loaded: the samples where both `right` and `left` (vertical foot
/// forces, any unit) are at least `threshold`, times the sample spacing `dt_s`.
pub fn double_support_s(right: &[f64], left: &[f64], dt_s: f64, threshold: f64) -> f64 {
    let both = right
        .iter()
        .zip(left)
        .filter(|(r, l)| **r >= threshold && **l >= threshold)
        .count();
    both as f64 * dt_s
}

/// Index and value of the largest (`max`) or smallest element of `v` (the first one on
/// ties); `None` if `v` is empty.
fn extreme(v: &[f64], max: bool) -> Option<(usize, f64)> {
    v.iter().copied().enumerate().reduce(|best, x| {
        let better = if max { x.1 > best.1 } else { x.1 < best.1 };
        if better {
            x
        } else {
            best
        }
    })
}

/// The peaks of a vertical force trace `force_bw` over one gait cycle (body weights,
/// evenly sampled, sample `k` at `100·k/n` %) over the stance: the longest cyclic run of
/// samples at or above `threshold_bw` (heel strike to toe-off, wrapping around 100/0 %).
/// First peak = maximum over the first half of the run, second peak = maximum over the
/// second half (the middle sample of an odd run belongs to the second), mid-stance minimum
/// = minimum from the first peak to the second. `None` if the stance has fewer than 3
/// samples.
pub fn vertical_grf_peaks(force_bw: &[f64], threshold_bw: f64) -> Option<GrfPeaks> {
    let n = force_bw.len();
    let loaded = |k: usize| force_bw[k % n] >= threshold_bw;
    let (start, len) = if n > 0 && (0..n).all(loaded) {
        (0, n)
    } else {
        (0..n)
            .filter(|&s| loaded(s) && !loaded(s + n - 1))
            .map(|s| (s, (0..n).take_while(|&k| loaded(s + k)).count()))
            .fold((0, 0), |best, run| if run.1 > best.1 { run } else { best })
    };
    if len < 3 {
        return None;
    }
    let stance: Vec<f64> = (0..len).map(|k| force_bw[(start + k) % n]).collect();
    let half = len / 2;
    let (i1, first) = extreme(&stance[..half], true)?;
    let (i2, second) = extreme(&stance[half..], true)?;
    let (_, min) = extreme(&stance[i1..=half + i2], false)?;
    let pct = |k: usize| 100.0 * k as f64 / n as f64;
    Some(GrfPeaks {
        first_peak_bw: first,
        midstance_min_bw: min,
        second_peak_bw: second,
        first_peak_after_strike_pct: pct(i1),
        second_peak_after_strike_pct: pct(half + i2),
        stance_start_pct: pct(start),
        stance_pct: pct(len),
    })
}

/// Cyclic distance, in % of the cycle, from `pct` to the nearest of `windows` (`[on, off]`
/// % of the cycle): 0 inside one, +∞ without windows.
pub fn distance_to_windows_pct(pct: f64, windows: &[[f64; 2]]) -> f64 {
    let cyclic = |a: f64, b: f64| {
        let d = (a - b).rem_euclid(100.0);
        d.min(100.0 - d)
    };
    windows
        .iter()
        .map(|&[on, off]| {
            if (on..=off).contains(&pct) {
                0.0
            } else {
                cyclic(pct, on).min(cyclic(pct, off))
            }
        })
        .fold(f64::INFINITY, f64::min)
}

/// A muscle group's activity `act` (ACT at `pct` % of the cycle, evenly sampled) against
/// its EMG `windows` (`[on, off]` % of the cycle). `None` if there are no samples.
pub fn group_activity(
    group: &str,
    pct: &[f64],
    act: &[f64],
    windows: &[[f64; 2]],
) -> Option<GroupActivity> {
    let (i, peak) = extreme(act, true)?;
    let peak_at = *pct.get(i)?;
    let inside = |p: f64| windows.iter().any(|&[on, off]| (on..=off).contains(&p));
    let total: f64 = act.iter().sum();
    let within: f64 = pct
        .iter()
        .zip(act)
        .filter(|(p, _)| inside(**p))
        .map(|(_, a)| a)
        .sum();
    let distance = distance_to_windows_pct(peak_at, windows);
    Some(GroupActivity {
        group: group.to_string(),
        peak_act: peak,
        peak_at_pct: peak_at,
        share_in_emg_window: (total > 0.0).then(|| within / total),
        emg_windows_pct: windows.to_vec(),
        peak_in_window: distance == 0.0,
        peak_near_window: distance <= NEAR_WINDOW_PCT,
    })
}

/// The generalised positions at the end of the step (time `round(T/h)·h`): the final state
/// of a one-step run, else the first recorded state at or after the step's end.
fn end_of_step_qpos<P: PhysicsModel>(
    model: &GaitModel<P>,
    step_s: f64,
    o: &Outcome,
    tr: &Trajectory,
) -> Result<[f64; NQ], MetricsError> {
    let h = model.timestep();
    let end = (step_s / h).round().max(1.0) * h;
    if (o.duration_s - end).abs() < 0.5 * h {
        return Ok(o.final_state.qpos);
    }
    let incomplete = MetricsError::IncompleteStep {
        simulated_s: o.duration_s,
        step_s,
    };
    if o.duration_s < end {
        return Err(incomplete);
    }
    tr.time
        .iter()
        .zip(&tr.qpos)
        .find(|(t, _)| **t >= end - 0.5 * h)
        .map(|(_, q)| *q)
        .ok_or(incomplete)
}

/// Measures the gait metrics of the first step (duration `step_s`, right heel strike →
/// left heel strike) of a simulation of `model` that recorded a trajectory (see the
/// module docs for every definition).
///
/// # Errors
/// [`MetricsError::NoTrajectory`], [`MetricsError::IncompleteStep`] (the run stopped before
/// the step's end), [`MetricsError::TooFewSamples`], [`MetricsError::MissingChannel`], or
/// [`MetricsError::Gait`] if the reference data or the model's kinematics fail.
pub fn gait_metrics<P: PhysicsModel>(
    model: &GaitModel<P>,
    step_s: f64,
    o: &Outcome,
) -> Result<GaitMetrics, MetricsError> {
    let tr = o.trajectory.as_ref().ok_or(MetricsError::NoTrajectory)?;
    let n = tr.time.iter().filter(|t| **t < step_s).count();
    if n < 4 {
        return Err(MetricsError::TooFewSamples(n));
    }
    if tr.act.len() < n {
        return Err(MetricsError::MissingChannel("act"));
    }
    if tr.contact_force_n.len() < n {
        return Err(MetricsError::MissingChannel("contact_force_n"));
    }
    let end_q = end_of_step_qpos(model, step_s, o, tr)?;
    // positions of the heels and the centre of mass from the kinematics of a state
    let mut body = model.physics().new_body()?;
    let mut place = |q: &[f64; NQ]| -> Result<([f64; 2], f64), GaitError> {
        body.set_state(0.0, q, &[0.0; NQ])?;
        let com = whole_body_com(&body.frames(), model.physics().inertia());
        Ok(([body.site(0)[0], body.site(2)[0]], com[0]))
    };
    let ([heel_r, _], com0) = place(&o.initial_state.qpos)?;
    let ([_, heel_l], com1) = place(&end_q)?;

    let w = WinterGait::shipped()?;
    let (pct, angles) = joint_cycles(tr, step_s)?;
    let deg = |v: &[f64], max: bool| extreme(v, max).map_or(f64::NAN, |(_, x)| x.to_degrees());
    let swing: Vec<f64> = pct
        .iter()
        .zip(&angles[1])
        .filter(|(p, _)| **p >= 50.0)
        .map(|(_, a)| *a)
        .collect();

    let weight_n = model.body_mass_kg() * GRAVITY;
    let foot = |k: usize, s: Side| {
        let f = &tr.contact_force_n[k];
        match s {
            Side::Right => f[0][1] + f[1][1],
            Side::Left => f[2][1] + f[3][1],
        }
    };
    let (_, foot_n) = right_leg_cycle(&tr.time, step_s, foot);
    let dt = (tr.time[n - 1] - tr.time[0]) / (n - 1) as f64;
    let loaded_n = LOADED_FOOT_BW * weight_n;
    let double_support = double_support_s(&foot_n[..n], &foot_n[n..], dt, loaded_n);
    let foot_bw: Vec<f64> = foot_n.iter().map(|f| f / weight_n).collect();

    let bursts = cycle_bursts()?;
    let mut muscle_groups = Vec::new();
    for (g, name) in MUSCLE_GROUPS.iter().enumerate() {
        // right muscles are 0..8, left 8..16 (names::muscle_name)
        let (p, act) = right_leg_cycle(&tr.time, step_s, |k, s| match s {
            Side::Right => tr.act[k][g],
            Side::Left => tr.act[k][g + MUSCLE_GROUPS.len()],
        });
        muscle_groups.extend(group_activity(name, &p, &act, &bursts[g]));
    }

    Ok(GaitMetrics {
        step_duration_s: step_s,
        step_length_m: heel_l - heel_r,
        com_distance_m: com1 - com0,
        cadence_steps_per_min: 60.0 / step_s,
        double_support_s: double_support,
        swing_knee_peak_deg: -deg(&swing, false),
        hip_flexion_peak_deg: deg(&angles[0], true),
        hip_extension_peak_deg: deg(&angles[0], false),
        ankle_plantarflexion_peak_deg: deg(&angles[2], false),
        winter: winter_fit(&w, &pct, &angles),
        grf: vertical_grf_peaks(&foot_bw, LOADED_FOOT_BW),
        muscle_groups,
        samples: n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TAU: f64 = std::f64::consts::TAU;

    #[test]
    fn winter_plus_an_offset_correlates_perfectly_with_the_offset_as_rms() {
        let w = WinterGait::shipped().unwrap();
        let off = 7f64.to_radians();
        let angles = winter_angles(&w, &w.percent).map(|v| v.iter().map(|a| a + off).collect());
        let fit = winter_fit(&w, &w.percent, &angles);
        for j in [fit.hip, fit.knee, fit.ankle] {
            assert!((j.r - 1.0).abs() < 1e-12, "{j:?}");
            assert!((j.rms_deg - 7.0).abs() < 1e-9, "{j:?}");
        }
    }

    #[test]
    fn a_shifted_sine_has_the_analytic_correlation_and_rms() {
        // over whole periods: r = cos φ, RMS of sin x − sin(x + φ) = sqrt(1 − cos φ)
        let n = 100;
        for phi in [0.3f64, 1.0, 2.0] {
            let x: Vec<f64> = (0..n).map(|k| TAU * k as f64 / n as f64).collect();
            let a: Vec<f64> = x.iter().map(|x| x.sin()).collect();
            let b: Vec<f64> = x.iter().map(|x| (x + phi).sin()).collect();
            assert!((pearson(&a, &b) - phi.cos()).abs() < 1e-12);
            let rms = mean_squared_difference(&a, &b).sqrt();
            assert!((rms - (1.0 - phi.cos()).sqrt()).abs() < 1e-12, "{rms}");
        }
        assert!(pearson(&[1.0, 1.0], &[1.0, 2.0]).is_nan());
    }

    #[test]
    fn the_cycle_is_the_right_leg_then_the_left_half_a_cycle_on() {
        let time = [0.0, 0.1, 0.2, 0.3, 0.4];
        let (pct, v) = right_leg_cycle(&time, 0.4, |k, s| match s {
            Side::Right => k as f64,
            Side::Left => 10.0 + k as f64,
        });
        assert_eq!(pct, [0.0, 12.5, 25.0, 37.5, 50.0, 62.5, 75.0, 87.5]);
        assert_eq!(v, [0.0, 1.0, 2.0, 3.0, 10.0, 11.0, 12.0, 13.0]);
    }

    #[test]
    fn a_synthetic_contact_trace_gives_its_double_support() {
        // 100 samples of 4 ms: left loaded for 0..25 and 95..100, right from sample 2 on
        let left: Vec<f64> = (0..100)
            .map(|k| if !(25..95).contains(&k) { 300.0 } else { 0.0 })
            .collect();
        let right: Vec<f64> = (0..100).map(|k| if k >= 2 { 500.0 } else { 1.0 }).collect();
        let ds = double_support_s(&right, &left, 0.004, 36.8);
        assert!((ds - (23.0 + 5.0) * 0.004).abs() < 1e-12, "{ds}");
        // a threshold above the left foot's load: no double support
        assert_eq!(double_support_s(&right, &left, 0.004, 400.0), 0.0);
    }

    #[test]
    fn a_synthetic_double_hump_gives_its_peaks() {
        // swing, then 60 samples of stance: up to 1.2 at 10, down to 0.7 at 30, up to 1.1
        // at 45, down to 0.1 at the end; then swing again
        let stance: Vec<f64> = (0..60)
            .map(|k| {
                let k = k as f64;
                let lerp =
                    |k0: f64, f0: f64, k1: f64, f1: f64| f0 + (k - k0) / (k1 - k0) * (f1 - f0);
                if k <= 10.0 {
                    lerp(0.0, 0.1, 10.0, 1.2)
                } else if k <= 30.0 {
                    lerp(10.0, 1.2, 30.0, 0.7)
                } else if k <= 45.0 {
                    lerp(30.0, 0.7, 45.0, 1.1)
                } else {
                    lerp(45.0, 1.1, 59.0, 0.1)
                }
            })
            .collect();
        let mut trace = vec![0.0; 5];
        trace.extend(&stance);
        trace.extend(vec![0.0; 35]);
        let p = vertical_grf_peaks(&trace, 0.05).unwrap();
        assert!((p.first_peak_bw - 1.2).abs() < 1e-12, "{p:?}");
        assert!((p.midstance_min_bw - 0.7).abs() < 1e-12, "{p:?}");
        assert!((p.second_peak_bw - 1.1).abs() < 1e-12, "{p:?}");
        assert_eq!(
            [
                p.first_peak_after_strike_pct,
                p.second_peak_after_strike_pct
            ],
            [10.0, 45.0]
        );
        assert_eq!([p.stance_start_pct, p.stance_pct], [5.0, 60.0]);
        // the same stance wrapped around the end of the cycle: same peaks
        trace.rotate_left(50);
        let q = vertical_grf_peaks(&trace, 0.05).unwrap();
        assert_eq!(q.stance_start_pct, 55.0);
        assert_eq!(
            [q.first_peak_bw, q.midstance_min_bw, q.second_peak_bw],
            [p.first_peak_bw, p.midstance_min_bw, p.second_peak_bw]
        );
        // a second, shorter loaded run (a touch in swing) is not the stance
        trace[30] = 2.0;
        assert_eq!(vertical_grf_peaks(&trace, 0.05), Some(q));
        // a foot never loaded has no peaks
        assert_eq!(vertical_grf_peaks(&[0.0; 10], 0.05), None);
        assert_eq!(vertical_grf_peaks(&[], 0.05), None);
    }

    #[test]
    fn winters_own_grf_has_its_published_shape() {
        let w = WinterGait::shipped().unwrap();
        let p = vertical_grf_peaks(&w.grf_y_bw, LOADED_FOOT_BW).unwrap();
        assert_eq!(p.first_peak_bw, 1.1030); // 14 % of the cycle
        assert!(p.midstance_min_bw < 0.8 && p.second_peak_bw > 1.0, "{p:?}");
        assert!((55.0..70.0).contains(&p.stance_pct), "{p:?}");
    }

    #[test]
    fn a_known_activation_trace_gives_its_peak_and_share() {
        // ACT 0.5 inside [10, 30] %, 0.1 elsewhere, a spike of 0.8 at 40 %
        let pct: Vec<f64> = (0..100).map(f64::from).collect();
        let mut act: Vec<f64> = pct
            .iter()
            .map(|p| if (10.0..=30.0).contains(p) { 0.5 } else { 0.1 })
            .collect();
        act[40] = 0.8;
        let g = group_activity("x", &pct, &act, &[[10.0, 30.0]]).unwrap();
        assert_eq!(g.peak_act, 0.8);
        assert_eq!(g.peak_at_pct, 40.0);
        let share = 21.0 * 0.5 / (21.0 * 0.5 + 78.0 * 0.1 + 0.8);
        assert!((g.share_in_emg_window.unwrap() - share).abs() < 1e-12);
        assert!(!g.peak_in_window && g.peak_near_window);
        // 15 % past the window is not near it
        act[40] = 0.1;
        act[45] = 0.8;
        let g = group_activity("x", &pct, &act, &[[10.0, 30.0]]).unwrap();
        assert!(!g.peak_in_window && !g.peak_near_window);
        // a window that wraps around 100/0: 99 % is inside, 3 % from it near
        assert_eq!(
            distance_to_windows_pct(99.0, &[[0.0, 24.0], [94.0, 100.0]]),
            0.0
        );
        assert!((distance_to_windows_pct(91.0, &[[0.0, 24.0], [94.0, 100.0]]) - 3.0).abs() < 1e-12);
        assert!((distance_to_windows_pct(97.0, &[[0.0, 24.0]]) - 3.0).abs() < 1e-12);
        assert_eq!(distance_to_windows_pct(50.0, &[]), f64::INFINITY);
        // all zero: no share
        let g = group_activity("x", &pct, &[0.0; 100], &[[10.0, 30.0]]).unwrap();
        assert_eq!(g.share_in_emg_window, None);
    }
}
