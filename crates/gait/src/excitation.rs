//! Block excitations: the open-loop STIM pattern of one muscle over one step (UMB03,
//! "Locomotion": three consecutive blocks per muscle, 7 parameters).

use serde::{Deserialize, Serialize};

use crate::error::GaitError;

/// STIM outside the blocks unless a file says otherwise: 0, so a muscle that is "off"
/// relaxes to the muscle model's minimum active state ACT_min (1e-4) and liberates the
/// resting 1 W/kg (UMB03's heat floor).
pub const DEFAULT_STIM_FLOOR: f64 = 0.0;

/// Three consecutive excitation blocks of one muscle: switching times `t0 ≤ t1 ≤ t2 ≤ t3`
/// (s from the start of the step) and amplitudes `a1, a2, a3` (STIM, 0–1).
///
/// STIM(t) = `a1` on `[t0, t1)`, `a2` on `[t1, t2)`, `a3` on `[t2, t3)` and the floor
/// (see [`crate::StepParams::stim_floor`]) elsewhere in the step. Equal times make an
/// empty block, which is how an optimiser's cumulative time encoding reaches the bounds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockExcitation {
    /// Switching times t0..t3, s from the start of the step, non-decreasing.
    pub times_s: [f64; 4],
    /// Block amplitudes (STIM), each in `[0, 1]`.
    pub amplitudes: [f64; 3],
}

impl BlockExcitation {
    /// A pattern that stays at the floor the whole step (all blocks empty).
    pub fn off() -> Self {
        BlockExcitation {
            times_s: [0.0; 4],
            amplitudes: [0.0; 3],
        }
    }

    /// One block of amplitude `a` on `[on, off)`, floor elsewhere.
    pub fn single(on_s: f64, off_s: f64, a: f64) -> Self {
        BlockExcitation {
            times_s: [on_s, off_s, off_s, off_s],
            amplitudes: [a, a, a],
        }
    }

    /// Checks times are finite, non-negative and non-decreasing, amplitudes in `[0, 1]`.
    ///
    /// # Errors
    /// [`GaitError::InvalidExcitation`] naming the muscle and the problem.
    pub fn validate(&self, muscle: &str) -> Result<(), GaitError> {
        let bad = |what: String| GaitError::InvalidExcitation {
            muscle: muscle.to_string(),
            what,
        };
        for (k, t) in self.times_s.iter().enumerate() {
            if !t.is_finite() || *t < 0.0 {
                return Err(bad(format!("t{k} = {t} s must be finite and >= 0")));
            }
        }
        for k in 0..3 {
            if self.times_s[k + 1] < self.times_s[k] {
                return Err(bad(format!(
                    "switching times must be non-decreasing: t{} = {} > t{} = {}",
                    k,
                    self.times_s[k],
                    k + 1,
                    self.times_s[k + 1]
                )));
            }
        }
        for (k, a) in self.amplitudes.iter().enumerate() {
            if !(0.0..=1.0).contains(a) {
                return Err(bad(format!("amplitude a{} = {a} must be in [0, 1]", k + 1)));
            }
        }
        Ok(())
    }

    /// STIM at time `t_s` within the step, with `floor` outside the blocks.
    ///
    /// Written as selects (the last block that has begun, then the floor outside
    /// `[t0, t3)`), which compile without branches: a simulation asks every muscle every
    /// step, and the switching times make the branches unpredictable.
    #[inline]
    pub fn stim(&self, t_s: f64, floor: f64) -> f64 {
        let (t, a) = (&self.times_s, &self.amplitudes);
        let block = if t_s >= t[2] { a[2] } else { a[1] };
        let block = if t_s >= t[1] { block } else { a[0] };
        let inside = t_s >= t[0] && t_s < t[3];
        if inside {
            block
        } else {
            floor
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stim_follows_blocks_and_floor() {
        let e = BlockExcitation {
            times_s: [0.1, 0.2, 0.3, 0.4],
            amplitudes: [0.5, 0.7, 0.9],
        };
        assert_eq!(e.stim(0.0, 0.01), 0.01);
        assert_eq!(e.stim(0.1, 0.01), 0.5);
        assert_eq!(e.stim(0.25, 0.01), 0.7);
        assert_eq!(e.stim(0.35, 0.01), 0.9);
        assert_eq!(e.stim(0.4, 0.01), 0.01);
        assert!(e.validate("x").is_ok());
    }

    #[test]
    fn empty_blocks_are_skipped() {
        let e = BlockExcitation::single(0.1, 0.3, 0.6);
        assert_eq!(e.stim(0.2, 0.0), 0.6);
        assert_eq!(e.stim(0.3, 0.0), 0.0);
        assert_eq!(BlockExcitation::off().stim(0.0, 0.02), 0.02);
    }

    #[test]
    fn bad_patterns_are_rejected() {
        let mut e = BlockExcitation::single(0.1, 0.3, 0.6);
        e.times_s[2] = 0.05;
        assert!(matches!(
            e.validate("soleus_r"),
            Err(GaitError::InvalidExcitation { .. })
        ));
        let mut e = BlockExcitation::single(0.1, 0.3, 0.6);
        e.amplitudes[1] = 1.5;
        assert!(e.validate("soleus_r").is_err());
        let mut e = BlockExcitation::single(0.1, 0.3, 0.6);
        e.times_s[0] = f64::NAN;
        assert!(e.validate("soleus_r").is_err());
    }
}
