//! Perry's (1992) EMG on/off timing of the eight muscle groups (`data/emg-timing.json`, a
//! copy of `shared/reference/emg-timing.json`; source, conventions and caveats in its
//! `_meta`): when each group is active over the gait cycle of its own leg. The
//! calibration report judges fibre lengths inside these windows; the optimiser builds
//! its EMG start from them.

use serde::Deserialize;
use std::collections::BTreeMap;

use crate::error::GaitError;
use crate::names::MUSCLE_GROUPS;

/// The shipped EMG timing file.
pub const EMG_TIMING_JSON: &str = include_str!("../data/emg-timing.json");

#[derive(Deserialize)]
struct Group {
    bursts_pct_gait_cycle: Vec<[f64; 2]>,
}

#[derive(Deserialize)]
struct File {
    muscles: BTreeMap<String, Group>,
}

/// The bursts `[on, off]` (% of the gait cycle of the same leg, 0 = its heel strike) of
/// each group in [`MUSCLE_GROUPS`] order; a burst that wraps past 100 % is given as two.
///
/// # Errors
/// [`GaitError::Data`] if the file does not parse, lacks a group, or has a burst outside
/// 0–100 % or with `on > off`.
pub fn group_bursts() -> Result<[Vec<[f64; 2]>; 8], GaitError> {
    let file: File = serde_json::from_str(EMG_TIMING_JSON)
        .map_err(|e| GaitError::Data(format!("emg-timing.json: {e}")))?;
    let mut out: [Vec<[f64; 2]>; 8] = Default::default();
    for (g, o) in MUSCLE_GROUPS.iter().zip(out.iter_mut()) {
        let b = &file
            .muscles
            .get(*g)
            .ok_or_else(|| GaitError::Data(format!("emg-timing.json: no group {g}")))?
            .bursts_pct_gait_cycle;
        if let Some(w) = b
            .iter()
            .find(|w| !(0.0 <= w[0] && w[0] <= w[1] && w[1] <= 100.0))
        {
            return Err(GaitError::Data(format!(
                "emg-timing.json: {g} burst {w:?} is not inside 0-100 %"
            )));
        }
        o.clone_from(b);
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
    fn bursts_match_the_reference_file() {
        let b = group_bursts().unwrap();
        let g = |n: &str| MUSCLE_GROUPS.iter().position(|x| *x == n).unwrap();
        assert_eq!(b[g("soleus")], vec![[3.0, 52.0]]);
        assert_eq!(b[g("glutei")], vec![[0.0, 24.0], [94.0, 100.0]]);
        assert!(in_bursts(&b[g("glutei")], 96.0));
        assert!(!in_bursts(&b[g("glutei")], 50.0));
        assert!(in_bursts(&[[60.0, 100.0]], 0.0));
        assert!(!in_bursts(&b[g("soleus")], 0.0));
    }
}
