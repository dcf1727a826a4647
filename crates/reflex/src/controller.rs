//! The controller at run time: per leg a gait state and three delay lines (hip, knee,
//! ankle), turning each step's [`BodySensors`] into the 16 STIMs.

use metab_gait::names::{N_MUSCLES, Q_LEFT, Q_RIGHT, Q_ROOT_X, Q_TRUNK};
use metab_gait::physics::{PhysicsModel, PlanarBody};
use metab_gait::{GaitModel, GaitSim};
use serde::{Deserialize, Serialize};

use crate::delay::DelayLine;
use crate::laws::{leg_stims, AnkleSensors, HipSensors, KneeSensors};
use crate::params::ReflexController;
use crate::phase::{initial_phase, next_phase, GaitPhase, LegContact};

/// Muscle-group indices within a leg (`metab_gait::names::MUSCLE_GROUPS` order).
mod group {
    pub const HFL: usize = 0;
    pub const GLU: usize = 1;
    pub const HAM: usize = 2;
    pub const RF: usize = 3;
    pub const VAS: usize = 4;
    pub const GAS: usize = 5;
    pub const SOL: usize = 6;
    pub const TA: usize = 7;
}

/// What the body senses at one instant (undelayed).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BodySensors {
    /// Muscle force F/FMAX (model order: right muscles, then left).
    pub force: [f64; N_MUSCLES],
    /// Muscle CE length LCE/LCEOPT.
    pub length: [f64; N_MUSCLES],
    /// Trunk pitch (forward lean), rad.
    pub pitch: f64,
    /// Trunk pitch rate, rad/s.
    pub pitch_rate: f64,
    /// Knee flexion of the right and left leg, rad.
    pub knee_flexion: [f64; 2],
    /// Knee flexion rate, rad/s.
    pub knee_flexion_rate: [f64; 2],
    /// Leg load (vertical ground force on the foot), body weights, right and left.
    pub load_bw: [f64; 2],
    /// Foot mid-point forward of the hip, m, right and left.
    pub foot_ahead_m: [f64; 2],
}

impl BodySensors {
    /// The senses of a running simulation: muscle forces of its last step (at the start
    /// of a run, the series elastic force of the initial state), CE lengths, trunk and
    /// knees from the state, leg loads from the last step's contact forces (at the start,
    /// a foot whose lowest point is within 5 mm of the ground counts as loaded by half the
    /// body weight), foot positions from the engine's sites.
    pub fn of<P: PhysicsModel>(sim: &GaitSim<'_, P>, first: bool) -> Self {
        let model: &GaitModel<P> = sim.model();
        let body = sim.body();
        let q = body.qpos();
        let v = body.qvel();
        let state = sim.state();
        let rep = sim.last_step();
        let weight = model.body_mass_kg() * metab_gait::planar::GRAVITY;
        let mut s = BodySensors {
            pitch: -q[Q_TRUNK],
            pitch_rate: -v[Q_TRUNK],
            ..Default::default()
        };
        for i in 0..N_MUSCLES {
            let p = model.muscle(i);
            let f = if first {
                let lsee = model.lmtu(i, q) - state.lce[i];
                metab_muscle::see::see_force(p.k_see(), p.lslack(), lsee)
            } else {
                rep.force_n[i]
            };
            s.force[i] = f / p.fmax();
            s.length[i] = state.lce[i] / p.lce_opt();
        }
        for (leg, q0) in [Q_RIGHT, Q_LEFT].into_iter().enumerate() {
            s.knee_flexion[leg] = -q[q0 + 1];
            s.knee_flexion_rate[leg] = -v[q0 + 1];
            let (heel, toe) = (body.site(2 * leg), body.site(2 * leg + 1));
            s.foot_ahead_m[leg] = 0.5 * (heel[0] + toe[0]) - q[Q_ROOT_X];
            s.load_bw[leg] = if first {
                if heel[1].min(toe[1]) < 0.005 {
                    0.5
                } else {
                    0.0
                }
            } else {
                (rep.contact_force_n[2 * leg][1] + rep.contact_force_n[2 * leg + 1][1]) / weight
            };
        }
        s
    }

    fn contact(&self, leg: usize) -> LegContact {
        LegContact {
            load_bw: self.load_bw[leg],
            foot_ahead_m: self.foot_ahead_m[leg],
        }
    }
}

/// Signals on the hip delay line of a leg: F_GLU, F_HAM, l_HFL, l_HAM, l_RF, pitch,
/// pitch rate, leg load.
const HIP_K: usize = 8;
/// Knee line: F_VAS, knee flexion, its rate, the other leg's load.
const KNEE_K: usize = 4;
/// Ankle line: F_SOL, F_GAS, l_TA.
const ANKLE_K: usize = 3;

/// The delay lines of one leg.
#[derive(Debug, Clone, PartialEq)]
struct LegLines {
    hip: DelayLine<HIP_K>,
    knee: DelayLine<KNEE_K>,
    ankle: DelayLine<ANKLE_K>,
}

/// A reflex controller running (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ReflexRuntime {
    params: ReflexController,
    lines: [LegLines; 2],
    phase: [GaitPhase; 2],
    started: bool,
}

impl ReflexRuntime {
    /// A controller at the start of a run, with timestep `h_s`.
    pub fn new(params: &ReflexController, h_s: f64) -> Self {
        let d = &params.delays;
        let leg = || LegLines {
            hip: DelayLine::new(d.hip_s, h_s),
            knee: DelayLine::new(d.knee_s, h_s),
            ankle: DelayLine::new(d.ankle_s, h_s),
        };
        ReflexRuntime {
            params: params.clone(),
            lines: [leg(), leg()],
            phase: [GaitPhase::Swing; 2],
            started: false,
        }
    }

    /// The state of each leg (right, left) after the last [`Self::step`].
    pub fn phases(&self) -> [GaitPhase; 2] {
        self.phase
    }

    /// The controller's parameters.
    pub fn params(&self) -> &ReflexController {
        &self.params
    }

    /// Takes the sensors of this instant: updates each leg's state, pushes the samples
    /// into the delay lines and returns the 16 STIMs (model order) from the delayed
    /// samples.
    pub fn step(&mut self, s: &BodySensors) -> [f64; N_MUSCLES] {
        let sm = &self.params.state_machine;
        let c = [s.contact(0), s.contact(1)];
        if self.started {
            let next = [
                next_phase(sm, self.phase[0], &c[0], &c[1]),
                next_phase(sm, self.phase[1], &c[1], &c[0]),
            ];
            self.phase = next;
        } else {
            self.phase = [
                initial_phase(sm, &c[0], &c[1]),
                initial_phase(sm, &c[1], &c[0]),
            ];
            self.started = true;
        }
        let mut stim = [0.0; N_MUSCLES];
        for leg in 0..2 {
            let m = 8 * leg;
            let (f, l) = (&s.force[m..m + 8], &s.length[m..m + 8]);
            let lines = &mut self.lines[leg];
            lines.hip.push([
                f[group::GLU],
                f[group::HAM],
                l[group::HFL],
                l[group::HAM],
                l[group::RF],
                s.pitch,
                s.pitch_rate,
                s.load_bw[leg],
            ]);
            lines.knee.push([
                f[group::VAS],
                s.knee_flexion[leg],
                s.knee_flexion_rate[leg],
                s.load_bw[1 - leg],
            ]);
            lines
                .ankle
                .push([f[group::SOL], f[group::GAS], l[group::TA]]);
            let [f_glu, f_ham, l_hfl, l_ham, l_rf, pitch, pitch_rate, load_bw] =
                lines.hip.delayed();
            let [f_vas, knee_flexion, knee_flexion_rate, contralateral_load_bw] =
                lines.knee.delayed();
            let [f_sol, f_gas, l_ta] = lines.ankle.delayed();
            let out = leg_stims(
                &self.params,
                self.phase[leg],
                &HipSensors {
                    f_glu,
                    f_ham,
                    l_hfl,
                    l_ham,
                    l_rf,
                    pitch,
                    pitch_rate,
                    load_bw,
                },
                &KneeSensors {
                    f_vas,
                    knee_flexion,
                    knee_flexion_rate,
                    contralateral_load_bw,
                },
                &AnkleSensors { f_sol, f_gas, l_ta },
            );
            stim[m..m + 8].copy_from_slice(&out);
        }
        stim
    }
}
