//! The gait state machine of each leg (after SCONE's `GaitStateController`):
//! early stance → late stance → lift-off → swing → landing → early stance.
//!
//! * A leg is **loaded** when its load exceeds
//!   [`StateMachine::stance_load_threshold_bw`].
//! * Early stance becomes **late stance** when the foot is no more than
//!   [`StateMachine::late_stance_foot_ahead_m`] ahead of the hip.
//! * A stance leg enters **lift-off** (the trailing leg of double support) when the other
//!   leg is loaded and its foot is in front of this one.
//! * A stance or lift-off leg that is no longer loaded is in **swing**.
//! * Swing becomes **landing** when the foot is more than
//!   [`StateMachine::landing_foot_ahead_m`] ahead of the hip.
//! * A swing or landing leg that is loaded is in **early stance**.
//!
//! The state machine reads the current leg load and foot position (as SCONE's does);
//! the reflexes it gates read delayed muscle and joint sensors ([`crate::delay`]).

use serde::{Deserialize, Serialize};

use crate::params::StateMachine;

/// The state of one leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GaitPhase {
    /// Loaded, foot ahead of the hip.
    EarlyStance,
    /// Loaded, foot under or behind the hip.
    LateStance,
    /// Loaded while the other leg is loaded in front: the trailing leg of double support.
    Liftoff,
    /// Unloaded.
    Swing,
    /// Unloaded, foot well ahead of the hip: preparing to land.
    Landing,
}

impl GaitPhase {
    /// Early stance, late stance or lift-off: the foot bears weight.
    pub fn is_stance(self) -> bool {
        matches!(
            self,
            GaitPhase::EarlyStance | GaitPhase::LateStance | GaitPhase::Liftoff
        )
    }
    /// All five, in cycle order.
    pub const ALL: [GaitPhase; 5] = [
        GaitPhase::EarlyStance,
        GaitPhase::LateStance,
        GaitPhase::Liftoff,
        GaitPhase::Swing,
        GaitPhase::Landing,
    ];
}

/// What the state machine senses of one leg.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LegContact {
    /// Vertical ground force on the foot (heel + toe), body weights.
    pub load_bw: f64,
    /// The foot's mid-point forward of the hip joint, m.
    pub foot_ahead_m: f64,
}

/// The state of a leg at the start of a run, from where its foot is: loaded and behind
/// the other loaded foot → lift-off; loaded → early or late stance by its position;
/// unloaded → swing or landing by its position.
pub fn initial_phase(p: &StateMachine, this: &LegContact, other: &LegContact) -> GaitPhase {
    let loaded = |l: &LegContact| l.load_bw > p.stance_load_threshold_bw;
    if loaded(this) {
        if loaded(other) && other.foot_ahead_m > this.foot_ahead_m {
            GaitPhase::Liftoff
        } else if this.foot_ahead_m <= p.late_stance_foot_ahead_m {
            GaitPhase::LateStance
        } else {
            GaitPhase::EarlyStance
        }
    } else if this.foot_ahead_m > p.landing_foot_ahead_m {
        GaitPhase::Landing
    } else {
        GaitPhase::Swing
    }
}

/// The leg's next state (see the module docs for the rules).
pub fn next_phase(
    p: &StateMachine,
    phase: GaitPhase,
    this: &LegContact,
    other: &LegContact,
) -> GaitPhase {
    let loaded = this.load_bw > p.stance_load_threshold_bw;
    let other_in_front =
        other.load_bw > p.stance_load_threshold_bw && other.foot_ahead_m > this.foot_ahead_m;
    match phase {
        GaitPhase::EarlyStance | GaitPhase::LateStance if !loaded => GaitPhase::Swing,
        GaitPhase::EarlyStance | GaitPhase::LateStance if other_in_front => GaitPhase::Liftoff,
        GaitPhase::EarlyStance if this.foot_ahead_m <= p.late_stance_foot_ahead_m => {
            GaitPhase::LateStance
        }
        GaitPhase::Liftoff if !loaded => GaitPhase::Swing,
        GaitPhase::Swing | GaitPhase::Landing if loaded => GaitPhase::EarlyStance,
        GaitPhase::Swing if this.foot_ahead_m > p.landing_foot_ahead_m => GaitPhase::Landing,
        same => same,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn machine() -> StateMachine {
        StateMachine {
            stance_load_threshold_bw: 0.15,
            late_stance_foot_ahead_m: 0.0,
            landing_foot_ahead_m: 0.1,
        }
    }

    /// A scripted stride of one leg against the other: every transition in order, once.
    #[test]
    fn a_scripted_contact_trace_runs_the_five_states_in_order() {
        let p = machine();
        let leg = |load_bw, foot_ahead_m| LegContact {
            load_bw,
            foot_ahead_m,
        };
        // (this leg, other leg, expected state after the sample)
        let trace = [
            (leg(0.5, 0.30), leg(0.6, -0.30), GaitPhase::EarlyStance), // loaded, ahead
            (leg(1.0, 0.10), leg(0.0, -0.20), GaitPhase::EarlyStance),
            (leg(1.0, -0.05), leg(0.0, 0.00), GaitPhase::LateStance), // passes the hip
            (leg(1.0, -0.20), leg(0.0, 0.20), GaitPhase::LateStance), // other in swing
            (leg(0.6, -0.30), leg(0.5, 0.30), GaitPhase::Liftoff),    // other lands ahead
            (leg(0.1, -0.35), leg(0.9, 0.25), GaitPhase::Swing),      // unloaded
            (leg(0.0, 0.05), leg(1.0, 0.00), GaitPhase::Swing),       // not far enough
            (leg(0.0, 0.20), leg(1.0, -0.10), GaitPhase::Landing),    // well ahead
            (leg(0.0, 0.30), leg(1.0, -0.25), GaitPhase::Landing),
            (leg(0.4, 0.30), leg(0.6, -0.30), GaitPhase::EarlyStance), // lands
        ];
        let mut phase = GaitPhase::Landing;
        for (k, (this, other, expect)) in trace.iter().enumerate() {
            phase = next_phase(&p, phase, this, other);
            assert_eq!(phase, *expect, "sample {k}");
        }
    }

    #[test]
    fn the_threshold_is_exclusive_and_a_stance_leg_that_loses_its_load_swings() {
        let p = machine();
        let at = LegContact {
            load_bw: 0.15,
            foot_ahead_m: 0.2,
        };
        let none = LegContact::default();
        assert_eq!(
            next_phase(&p, GaitPhase::Landing, &at, &none),
            GaitPhase::Landing
        );
        for s in [
            GaitPhase::EarlyStance,
            GaitPhase::LateStance,
            GaitPhase::Liftoff,
        ] {
            assert_eq!(next_phase(&p, s, &none, &at), GaitPhase::Swing);
        }
    }

    #[test]
    fn the_initial_state_follows_where_the_feet_are() {
        let p = machine();
        let lead = LegContact {
            load_bw: 0.0,
            foot_ahead_m: 0.3,
        };
        let trail = LegContact {
            load_bw: 1.0,
            foot_ahead_m: -0.3,
        };
        assert_eq!(initial_phase(&p, &lead, &trail), GaitPhase::Landing);
        assert_eq!(initial_phase(&p, &trail, &lead), GaitPhase::LateStance);
        let loaded_lead = LegContact {
            load_bw: 0.5,
            ..lead
        };
        assert_eq!(initial_phase(&p, &trail, &loaded_lead), GaitPhase::Liftoff);
        assert_eq!(
            initial_phase(&p, &loaded_lead, &trail),
            GaitPhase::EarlyStance
        );
    }
}
