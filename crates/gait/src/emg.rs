//! Perry's (1992) EMG on/off timing of the eight muscle groups, as shipped in
//! `data/emg-timing.json` (a copy of `shared/reference/emg-timing.json`; source and caveats
//! in its `_meta`): the bursts over the gait cycle of the same leg, and the windows they
//! give inside one step (right heel strike → left heel strike).
//!
//! The source gives timing only, no amplitudes, and marks the timings approximate (±5 % of
//! the cycle).

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::error::GaitError;
use crate::names::{muscle_name, MUSCLE_GROUPS, N_MUSCLES};

/// The shipped EMG timing file.
pub const EMG_TIMING_JSON: &str = include_str!("../data/emg-timing.json");

#[derive(Deserialize)]
struct Group {
    model_muscles: Vec<String>,
    bursts_pct_gait_cycle: Vec<[f64; 2]>,
    step_window_fraction_of_step: Windows,
}

#[derive(Deserialize)]
struct Windows {
    right: Vec<[f64; 2]>,
    left: Vec<[f64; 2]>,
}

#[derive(Deserialize)]
struct File {
    muscles: BTreeMap<String, Group>,
}

fn bad(what: String) -> GaitError {
    GaitError::Data(format!("emg-timing.json: {what}"))
}

fn file() -> Result<File, GaitError> {
    serde_json::from_str(EMG_TIMING_JSON).map_err(|e| bad(e.to_string()))
}

/// Perry's bursts of each muscle group ([`MUSCLE_GROUPS`] order), `[on, off]` in % of the
/// gait cycle of the same leg (0 = its heel strike); a burst that wraps around 100/0 is
/// given as two intervals.
///
/// # Errors
/// [`GaitError::Data`] if the embedded file lacks a group or holds a burst outside
/// `0 ≤ on ≤ off ≤ 100` (not expected).
pub fn cycle_bursts() -> Result<[Vec<[f64; 2]>; MUSCLE_GROUPS.len()], GaitError> {
    let f = file()?;
    let mut out: [Vec<[f64; 2]>; MUSCLE_GROUPS.len()] = Default::default();
    for (g, bursts) in MUSCLE_GROUPS.iter().zip(out.iter_mut()) {
        let group = f
            .muscles
            .get(*g)
            .ok_or_else(|| bad(format!("no group {g}")))?;
        if let Some(b) = group
            .bursts_pct_gait_cycle
            .iter()
            .find(|b| !(0.0 <= b[0] && b[0] <= b[1] && b[1] <= 100.0))
        {
            return Err(bad(format!("{g} has a burst {b:?} outside [0, 100] %")));
        }
        bursts.clone_from(&group.bursts_pct_gait_cycle);
    }
    Ok(out)
}

/// Step window `[on, off]` (fractions of the step) of each of the 16 muscles in model order,
/// `None` if the muscle has no burst in the step.
///
/// # Errors
/// [`GaitError::Data`] if the embedded file lacks a muscle or has more than one window of a
/// muscle in the step (not expected).
pub fn step_windows() -> Result<[Option<[f64; 2]>; N_MUSCLES], GaitError> {
    let f = file()?;
    let mut out = [None; N_MUSCLES];
    let mut seen = [false; N_MUSCLES];
    for (group, g) in &f.muscles {
        for (side, windows) in [
            ("r", &g.step_window_fraction_of_step.right),
            ("l", &g.step_window_fraction_of_step.left),
        ] {
            let i = (0..N_MUSCLES)
                .find(|&i| muscle_name(i) == format!("{group}_{side}"))
                .ok_or_else(|| bad(format!("no model muscle {group}_{side}")))?;
            if !g
                .model_muscles
                .iter()
                .any(|m| m.ends_with(&format!("_{side}")))
            {
                return Err(bad(format!("group {group} lists no {side} muscle")));
            }
            seen[i] = true;
            out[i] = match windows.as_slice() {
                [] => None,
                [w] if 0.0 <= w[0] && w[0] <= w[1] && w[1] <= 1.0 => Some(*w),
                other => {
                    return Err(bad(format!(
                        "{group}_{side} has windows {other:?}; expected at most one inside [0, 1]"
                    )))
                }
            };
        }
    }
    if let Some(i) = seen.iter().position(|s| !s) {
        return Err(bad(format!("no entry for {}", muscle_name(i))));
    }
    Ok(out)
}

/// Whether `pct` (% of the cycle) lies in one of `bursts` (ends included; 0 % and 100 %
/// are the same instant).
pub fn in_bursts(bursts: &[[f64; 2]], pct: f64) -> bool {
    bursts
        .iter()
        .any(|w| (w[0] <= pct && pct <= w[1]) || (w[1] >= 100.0 && pct == 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_match_the_reference_file() {
        let w = step_windows().unwrap();
        let idx = |n: &str| (0..N_MUSCLES).find(|&i| muscle_name(i) == n).unwrap();
        assert_eq!(w[idx("soleus_r")], Some([0.06, 1.0]));
        assert_eq!(w[idx("iliopsoas_r")], None);
        assert_eq!(w[idx("gastrocnemius_l")], None);
        assert_eq!(w[idx("hamstrings_l")], Some([0.58, 1.0]));
    }

    #[test]
    fn cycle_bursts_match_the_reference_file() {
        let b = cycle_bursts().unwrap();
        assert_eq!(b[0], vec![[60.0, 72.0]]); // iliopsoas
        assert_eq!(b[1], vec![[0.0, 24.0], [94.0, 100.0]]); // glutei
        assert_eq!(b[7], vec![[0.0, 9.0], [54.0, 100.0]]); // tibialis anterior
    }
}
