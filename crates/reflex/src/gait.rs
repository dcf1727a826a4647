//! Gait metrics of a closed-loop walk, stride-averaged, in the shape of
//! [`metab_gait::metrics::GaitMetrics`] (the `gait` object of `walk simulate`).
//!
//! Strides are right heel strike to right heel strike ([`crate::walk::HeelStrike`]) after
//! the settling time. Each stride's samples are mapped to 0–100 % of it and interpolated
//! linearly onto a grid of [`GRID`] points (0, 1, …, 99 %); the curves (right hip, knee,
//! ankle, right foot's vertical force, right muscles' ACT) are averaged over the strides
//! and compared with Winter's angles, the GRF double hump and Perry's EMG windows as for
//! one open-loop step. Step time, step length and centre-of-mass travel per step are
//! means over the steps after the settling time; double support is the mean time per step
//! with both feet loaded ([`LOADED_FOOT_BW`]).

use metab_gait::emg::cycle_bursts;
use metab_gait::metrics::{
    group_activity, vertical_grf_peaks, winter_fit, GaitMetrics, MetricsError, LOADED_FOOT_BW,
};
use metab_gait::names::{MUSCLE_GROUPS, Q_RIGHT};
use metab_gait::planar::GRAVITY;
use metab_gait::winter::WinterGait;
use metab_gait::Trajectory;

use crate::walk::WalkOutcome;

/// Points of the stride grid (one per % of the stride).
pub const GRID: usize = 100;

/// The stride-averaged curves of a walk on the [`GRID`] (percent of the stride).
#[derive(Debug, Clone, PartialEq)]
pub struct StrideCurves {
    /// Percent of the stride of each grid point.
    pub pct: Vec<f64>,
    /// Right hip, knee and ankle angles, rad (gait2d signs).
    pub angles: [Vec<f64>; 3],
    /// Right foot's vertical ground force, body weights.
    pub foot_grf_bw: Vec<f64>,
    /// Right muscles' ACT, [`MUSCLE_GROUPS`] order.
    pub act: [Vec<f64>; 8],
    /// Strides averaged.
    pub strides: usize,
    /// Samples used.
    pub samples: usize,
}

/// Linear interpolation of `(x, y)` samples (increasing x) at `at`, clamped at the ends.
fn interp(x: &[f64], y: &[f64], at: f64) -> f64 {
    match x.iter().position(|&v| v >= at) {
        None => *y.last().unwrap_or(&f64::NAN),
        Some(0) => y[0],
        Some(k) => {
            let f = (at - x[k - 1]) / (x[k] - x[k - 1]);
            y[k - 1] + f * (y[k] - y[k - 1])
        }
    }
}

/// The right strides after `from_s`: `(start, end)` times of successive right heel
/// strikes.
pub fn strides(o: &WalkOutcome, from_s: f64) -> Vec<(f64, f64)> {
    let right: Vec<f64> = o
        .heel_strikes
        .iter()
        .filter(|s| s.leg == 0 && s.t_s >= from_s)
        .map(|s| s.t_s)
        .collect();
    right.windows(2).map(|w| (w[0], w[1])).collect()
}

/// Stride-averaged curves of `tr` over `strides` (`None` without a stride of at least 4
/// samples).
pub fn stride_curves(
    tr: &Trajectory,
    strides: &[(f64, f64)],
    weight_n: f64,
) -> Option<StrideCurves> {
    let pct: Vec<f64> = (0..GRID).map(|k| 100.0 * k as f64 / GRID as f64).collect();
    let mut sum_angles: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; GRID]);
    let mut sum_grf = vec![0.0; GRID];
    let mut sum_act: [Vec<f64>; 8] = std::array::from_fn(|_| vec![0.0; GRID]);
    let (mut used, mut samples) = (0usize, 0usize);
    for &(a, b) in strides {
        let idx: Vec<usize> = (0..tr.time.len())
            .filter(|&k| tr.time[k] >= a && tr.time[k] <= b)
            .collect();
        if idx.len() < 4 {
            continue;
        }
        let x: Vec<f64> = idx
            .iter()
            .map(|&k| 100.0 * (tr.time[k] - a) / (b - a))
            .collect();
        let add = |sum: &mut Vec<f64>, y: Vec<f64>| {
            for (g, p) in pct.iter().enumerate() {
                sum[g] += interp(&x, &y, *p);
            }
        };
        for j in 0..3 {
            add(
                &mut sum_angles[j],
                idx.iter().map(|&k| tr.qpos[k][Q_RIGHT + j]).collect(),
            );
        }
        add(
            &mut sum_grf,
            idx.iter()
                .map(|&k| (tr.contact_force_n[k][0][1] + tr.contact_force_n[k][1][1]) / weight_n)
                .collect(),
        );
        for g in 0..8 {
            add(&mut sum_act[g], idx.iter().map(|&k| tr.act[k][g]).collect());
        }
        used += 1;
        samples += idx.len();
    }
    if used == 0 {
        return None;
    }
    let mean = |v: &mut Vec<f64>| v.iter_mut().for_each(|x| *x /= used as f64);
    sum_angles.iter_mut().for_each(mean);
    mean(&mut sum_grf);
    sum_act.iter_mut().for_each(mean);
    Some(StrideCurves {
        pct,
        angles: sum_angles,
        foot_grf_bw: sum_grf,
        act: sum_act,
        strides: used,
        samples,
    })
}

/// The gait metrics of a walk that recorded its trajectory, over the strides after
/// `from_s` (see the module docs). `Ok(None)` if there is no full stride after it.
///
/// # Errors
/// [`MetricsError::NoTrajectory`] without a trajectory; [`MetricsError::Gait`] if the
/// reference data fail to load.
pub fn stride_metrics(o: &WalkOutcome, from_s: f64) -> Result<Option<GaitMetrics>, MetricsError> {
    let tr = o.trajectory.as_ref().ok_or(MetricsError::NoTrajectory)?;
    let weight_n = o.body_mass_kg * GRAVITY;
    let st = strides(o, from_s);
    let Some(c) = stride_curves(tr, &st, weight_n) else {
        return Ok(None);
    };
    let w = WinterGait::shipped()?;
    let bursts = cycle_bursts()?;
    let steps: Vec<_> = o
        .heel_strikes
        .windows(2)
        .filter(|s| s[0].t_s >= from_s)
        .collect();
    let n_steps = steps.len().max(1) as f64;
    let step_s = steps.iter().map(|s| s[1].t_s - s[0].t_s).sum::<f64>() / n_steps;
    let step_length = steps
        .iter()
        .map(|s| s[1].heel_x_m - s[0].heel_x_m)
        .sum::<f64>()
        / n_steps;
    let com_at = |t: f64| o.marks.iter().find(|m| m.t_s == t).map(|m| m.com_x_m);
    let com_distance = steps
        .iter()
        .filter_map(|s| Some(com_at(s[1].t_s)? - com_at(s[0].t_s)?))
        .sum::<f64>()
        / n_steps;
    // double support: samples in the steps with both feet loaded
    let (t0, t1) = (
        steps.first().map_or(f64::NAN, |s| s[0].t_s),
        steps.last().map_or(f64::NAN, |s| s[1].t_s),
    );
    let dt = if tr.time.len() > 1 {
        tr.time[1] - tr.time[0]
    } else {
        0.0
    };
    let loaded = LOADED_FOOT_BW * weight_n;
    let both = (0..tr.time.len())
        .filter(|&k| tr.time[k] >= t0 && tr.time[k] < t1)
        .filter(|&k| {
            let f = &tr.contact_force_n[k];
            f[0][1] + f[1][1] >= loaded && f[2][1] + f[3][1] >= loaded
        })
        .count();
    let extreme = |v: &[f64], max: bool| {
        v.iter()
            .copied()
            .fold(
                if max {
                    f64::NEG_INFINITY
                } else {
                    f64::INFINITY
                },
                |a, x| {
                    if max {
                        a.max(x)
                    } else {
                        a.min(x)
                    }
                },
            )
            .to_degrees()
    };
    let swing: Vec<f64> = c.angles[1][GRID / 2..].to_vec();
    let muscle_groups = MUSCLE_GROUPS
        .iter()
        .enumerate()
        .filter_map(|(g, name)| group_activity(name, &c.pct, &c.act[g], &bursts[g]))
        .collect();
    Ok(Some(GaitMetrics {
        step_duration_s: step_s,
        step_length_m: step_length,
        com_distance_m: com_distance,
        cadence_steps_per_min: 60.0 / step_s,
        double_support_s: both as f64 * dt / n_steps,
        swing_knee_peak_deg: -extreme(&swing, false),
        hip_flexion_peak_deg: extreme(&c.angles[0], true),
        hip_extension_peak_deg: extreme(&c.angles[0], false),
        ankle_plantarflexion_peak_deg: extreme(&c.angles[2], false),
        winter: winter_fit(&w, &c.pct, &c.angles),
        grf: vertical_grf_peaks(&c.foot_grf_bw, LOADED_FOOT_BW),
        muscle_groups,
        samples: c.samples,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_is_linear_between_samples_and_clamped_outside() {
        let x = [0.0, 10.0, 20.0];
        let y = [1.0, 3.0, 2.0];
        assert_eq!(interp(&x, &y, 5.0), 2.0);
        assert_eq!(interp(&x, &y, 15.0), 2.5);
        assert_eq!(interp(&x, &y, -1.0), 1.0);
        assert_eq!(interp(&x, &y, 30.0), 2.0);
    }
}
