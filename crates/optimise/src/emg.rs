//! EMG-timed starting excitations (Perry 1992 on/off timing, [`metab_gait::emg`]).
//!
//! For each muscle the step window (fraction of the step, right heel strike → left heel
//! strike) gets a `high` block, the rest of the step `low` blocks: times
//! `[0, on, off, 1]·T`, amplitudes `[low, high, low]`. A muscle without a window in the step
//! gets `low` throughout. The source gives timing only, no amplitudes, and marks the
//! timings approximate (±5 % of the cycle): this is a starting point, never a target.

use metab_gait::emg::step_windows;
use metab_gait::names::N_MUSCLES;
use metab_gait::BlockExcitation;

use crate::error::OptimiseError;

/// Block excitations for a step of `step_s` seconds: `high` inside each muscle's window,
/// `low` elsewhere in the step.
///
/// # Errors
/// [`OptimiseError::Problem`] if the shipped EMG timing does not load (not expected).
pub fn emg_excitations(
    step_s: f64,
    low: f64,
    high: f64,
) -> Result<[BlockExcitation; N_MUSCLES], OptimiseError> {
    let w = step_windows().map_err(|e| OptimiseError::Problem(e.to_string()))?;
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
    use metab_gait::names::muscle_name;

    #[test]
    fn blocks_follow_the_windows() {
        let idx = |n: &str| (0..N_MUSCLES).find(|&i| muscle_name(i) == n).unwrap();
        let e = emg_excitations(0.5, 0.05, 0.4).unwrap();
        let s = e[idx("soleus_r")];
        assert_eq!(s.stim(0.02, 0.01), 0.05);
        assert_eq!(s.stim(0.2, 0.01), 0.4);
        for (i, p) in e.iter().enumerate() {
            p.validate(&muscle_name(i)).unwrap();
        }
    }
}
