//! EMG-timed starting excitations (Perry 1992 on/off timing: the gait crate's
//! `data/emg-timing.json`, a copy of `shared/reference/emg-timing.json`).
//!
//! For each muscle the step window (fraction of the step, right heel strike → left heel
//! strike) gets a `high` block, the rest of the step `low` blocks: times
//! `[0, on, off, 1]·T`, amplitudes `[low, high, low]`. A muscle without a window in the step
//! gets `low` throughout. The source gives timing only, no amplitudes, and marks the
//! timings approximate (±5 % of the cycle): this is a starting point, never a target.

use std::collections::BTreeMap;

use metab_gait::names::{muscle_name, N_MUSCLES};
use metab_gait::BlockExcitation;
use serde::Deserialize;

use crate::error::OptimiseError;

/// The shipped EMG timing file (the gait crate's).
pub use metab_gait::emg::EMG_TIMING_JSON;

#[derive(Deserialize)]
struct Group {
    model_muscles: Vec<String>,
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

/// Step window `[on, off]` (fractions of the step) of each of the 16 muscles in model order,
/// `None` if the muscle has no burst in the step.
pub fn step_windows() -> Result<[Option<[f64; 2]>; N_MUSCLES], OptimiseError> {
    let file: File = serde_json::from_str(EMG_TIMING_JSON)
        .map_err(|e| OptimiseError::Problem(format!("emg-timing.json: {e}")))?;
    let mut out = [None; N_MUSCLES];
    let mut seen = [false; N_MUSCLES];
    for (group, g) in &file.muscles {
        for (side, windows) in [
            ("r", &g.step_window_fraction_of_step.right),
            ("l", &g.step_window_fraction_of_step.left),
        ] {
            let i = (0..N_MUSCLES)
                .find(|&i| muscle_name(i) == format!("{group}_{side}"))
                .ok_or_else(|| {
                    OptimiseError::Problem(format!(
                        "emg-timing.json: no model muscle {group}_{side}"
                    ))
                })?;
            if !g
                .model_muscles
                .iter()
                .any(|m| m.ends_with(&format!("_{side}")))
            {
                return Err(OptimiseError::Problem(format!(
                    "emg-timing.json: group {group} lists no {side} muscle"
                )));
            }
            seen[i] = true;
            out[i] = match windows.as_slice() {
                [] => None,
                [w] if 0.0 <= w[0] && w[0] <= w[1] && w[1] <= 1.0 => Some(*w),
                other => {
                    return Err(OptimiseError::Problem(format!(
                        "emg-timing.json: {group}_{side} has windows {other:?}; expected at most one inside [0, 1]"
                    )))
                }
            };
        }
    }
    if let Some(i) = seen.iter().position(|s| !s) {
        return Err(OptimiseError::Problem(format!(
            "emg-timing.json has no entry for {}",
            muscle_name(i)
        )));
    }
    Ok(out)
}

/// Block excitations for a step of `step_s` seconds: `high` inside each muscle's window,
/// `low` elsewhere in the step.
pub fn emg_excitations(
    step_s: f64,
    low: f64,
    high: f64,
) -> Result<[BlockExcitation; N_MUSCLES], OptimiseError> {
    let w = step_windows()?;
    let mut out = [BlockExcitation::off(); N_MUSCLES];
    for i in 0..N_MUSCLES {
        out[i] = match w[i] {
            Some([on, off]) => BlockExcitation {
                times_s: [0.0, on * step_s, off * step_s, step_s],
                amplitudes: [low, high, low],
            },
            None => BlockExcitation {
                times_s: [0.0, 0.0, step_s, step_s],
                amplitudes: [low, low, low],
            },
        };
    }
    Ok(out)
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
        let e = emg_excitations(0.5, 0.05, 0.4).unwrap();
        let s = e[idx("soleus_r")];
        assert_eq!(s.stim(0.02, 0.01), 0.05);
        assert_eq!(s.stim(0.2, 0.01), 0.4);
        for (i, p) in e.iter().enumerate() {
            p.validate(&muscle_name(i)).unwrap();
        }
    }
}
