//! `simulate`: run one set of step parameters and summarise it.

use metab_energy::EnergyRates;
use serde::{Deserialize, Serialize};

use crate::error::GaitError;
use crate::initial::initial_state;
use crate::model::GaitModel;
use crate::names::{muscle_name, NQ, N_MUSCLES, Q_ROOT_Z};
use crate::params::{stim_at, SimOptions, StepParams};
use crate::physics::{PhysicsModel, PlanarBody, FIRST_NON_FOOT_SITE, SITES};
use crate::planar::{self, NB};
use crate::sim::{EnergyLedger, GaitSim, GaitState, MuscleLedger};

/// Energy of one muscle over the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MuscleEnergyReport {
    /// Muscle name.
    pub name: String,
    /// Muscle mass, kg.
    pub mass_kg: f64,
    /// Accumulated energy terms, J.
    #[serde(flatten)]
    pub energy: MuscleLedger,
    /// Mean metabolic rate, W per kg of muscle.
    pub mean_rate_w_per_kg: f64,
}

/// The first time something other than a foot point came near the ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundTouch {
    /// Time, s.
    pub time_s: f64,
    /// Site name (`hip`, `head`, `knee_r`, `knee_l`).
    pub site: String,
}

/// A recorded trajectory (every `every`-th step, starting with the initial state).
///
/// Entry `k` describes step `n = k·every`: the state at its start (`time`, `qpos`, `qvel`,
/// `act`, `lce`, and with detail `com`, `body_origin`, `sites`, `cumulative_energy_j`) and
/// what happened over it (`stim`, `force_n`, rates, contact forces, `vce`).
/// The detail fields are filled only with [`crate::params::RecordOptions::detail`] and are
/// empty otherwise.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Trajectory {
    /// Time, s.
    pub time: Vec<f64>,
    /// Generalised positions.
    pub qpos: Vec<[f64; NQ]>,
    /// Generalised velocities.
    pub qvel: Vec<[f64; NQ]>,
    /// STIM of each muscle over the following step.
    pub stim: Vec<[f64; N_MUSCLES]>,
    /// ACT of each muscle.
    pub act: Vec<[f64; N_MUSCLES]>,
    /// LCE of each muscle, m.
    pub lce: Vec<[f64; N_MUSCLES]>,
    /// Musculotendon force, N.
    pub force_n: Vec<[f64; N_MUSCLES]>,
    /// Metabolic rate of each muscle, W.
    pub muscle_rate_w: Vec<[f64; N_MUSCLES]>,
    /// Whole-body metabolic rate, W.
    pub whole_body_rate_w: Vec<f64>,
    /// Ground force `[x, z]` per contact point (heel_r, toe_r, heel_l, toe_l), N.
    pub contact_force_n: Vec<[[f64; 2]; 4]>,
    /// Detail: VCE of each muscle over the step, m/s (negative while shortening).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vce: Vec<[f64; N_MUSCLES]>,
    /// Detail: UMB03 energy-rate terms of each muscle over the step, W/kg of muscle: the
    /// numbers the ledger books (`total × mass` is `muscle_rate_w`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub energy_rates: Vec<[EnergyRates; N_MUSCLES]>,
    /// Detail: whole-body metabolic energy from the start of the run to `time`, J (the
    /// ledger's sum of `whole_body_rate_w × h` over the steps before).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cumulative_energy_j: Vec<f64>,
    /// Detail: whole-body centre of mass `[x, z]` at `time`, m.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub com: Vec<[f64; 2]>,
    /// Detail: body origins (joint centres) `[x, z]` at `time`, `names::BODIES` order, m.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub body_origin: Vec<[[f64; 2]; NB]>,
    /// Detail: sites `[x, z]` at `time`, `physics::SITES` order, m.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sites: Vec<[[f64; 2]; SITES.len()]>,
}

impl Trajectory {
    /// Appends the basic fields of one step: the state at its start and what happened
    /// over it (the detail fields are left alone).
    pub fn push_basic(&mut self, start: &GaitState, rep: &crate::sim::StepReport) {
        self.time.push(start.time);
        self.qpos.push(start.qpos);
        self.qvel.push(start.qvel);
        self.act.push(start.act);
        self.lce.push(start.lce);
        self.stim.push(rep.stim);
        self.force_n.push(rep.force_n);
        self.muscle_rate_w.push(rep.muscle_rate_w);
        self.whole_body_rate_w.push(rep.whole_body_rate_w);
        self.contact_force_n.push(rep.contact_force_n);
    }
}

/// Summary of one simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Simulated time, s (shorter than asked if the run stopped at a fall).
    pub duration_s: f64,
    /// Forward displacement of the whole-body centre of mass, m.
    pub distance_m: f64,
    /// `distance_m / duration_s`, m/s.
    pub mean_speed_m_per_s: f64,
    /// Whole-body metabolic energy (16 muscles + 1.2 W/kg of non-muscle tissue), J.
    pub metabolic_energy_j: f64,
    /// Mean whole-body metabolic rate, W per kg of body mass.
    pub metabolic_rate_w_per_kg: f64,
    /// Cost of transport, J/(kg·m) (+∞ if the body did not move forward).
    pub cost_of_transport_j_per_kg_m: f64,
    /// Energy of the non-muscle tissue, J.
    pub non_muscle_energy_j: f64,
    /// Per-muscle energy (model order).
    pub muscles: Vec<MuscleEnergyReport>,
    /// Work of the muscles, contact and passive joint moments on the skeleton, J.
    pub muscle_work_j: f64,
    /// Work of the ground contact forces, J.
    pub contact_work_j: f64,
    /// Work of the passive joint moments, J.
    pub passive_work_j: f64,
    /// Skeleton mechanical energy (kinetic + gravitational) at start and end, J.
    pub mechanical_energy_j: [f64; 2],
    /// Elastic energy stored in the joint limits and tendons at start and end, J
    /// ([`GaitSim::elastic_energy`]).
    #[serde(default)]
    pub elastic_energy_j: [f64; 2],
    /// Elastic energy stored in the ground under the heel/toe points at start and end, J
    /// ([`GaitSim::ground_energy`]). The contact work is the release of this store plus
    /// the (negative) work of the ground's damping and friction.
    #[serde(default)]
    pub ground_energy_j: [f64; 2],
    /// First touch of the ground by anything but the feet, if any.
    pub non_foot_contact: Option<GroundTouch>,
    /// Right heel strike, left toe-off and touchdown in the first step.
    #[serde(default)]
    pub foot_events: FootEvents,
    /// Foot slip: the horizontal distance the four heel/toe points travelled while each
    /// bore more than [`POINT_LOADED_N`], summed over the points, m (a foot that rolls
    /// over its heel and toe without sliding has none).
    #[serde(default)]
    pub foot_slip_m: f64,
    /// Largest vertical ground reaction force, both feet together, body weights.
    #[serde(default)]
    pub peak_vertical_grf_bw: f64,
    /// Time integral of the vertical ground reaction force (both feet together) above
    /// [`SimOptions::grf_limit_bw`], BW·s (0 for a step that stays below the limit).
    #[serde(default)]
    pub grf_excess_bw_s: f64,
    /// Time the hip fell below [`SimOptions::fall_hip_height_m`], if it did.
    pub fell_at_s: Option<f64>,
    /// Steps taken.
    pub steps: usize,
    /// Steps whose contact solve did not meet its tolerance.
    pub contact_unconverged_steps: usize,
    /// Largest number of contact Newton iterations in a step.
    pub contact_max_iterations: usize,
    /// Initial state.
    pub initial_state: GaitState,
    /// Final state.
    pub final_state: GaitState,
    /// Energy ledger.
    pub ledger: EnergyLedger,
    /// Trajectory, if asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<Trajectory>,
}

impl Outcome {
    /// Whether the run was clean: no fall, nothing but the feet on the ground.
    pub fn clean(&self) -> bool {
        self.fell_at_s.is_none() && self.non_foot_contact.is_none()
    }

    /// End minus start of the energy stores a step can borrow from, J: `[kinetic +
    /// gravitational, joint limits + tendons, ground under the feet]`
    /// ([`Self::mechanical_energy_j`], [`Self::elastic_energy_j`],
    /// [`Self::ground_energy_j`]). A periodic step gives back what it took: their sum is 0.
    pub fn stored_energy_changes_j(&self) -> [f64; 3] {
        let change = |e: [f64; 2]| e[1] - e[0];
        [
            change(self.mechanical_energy_j),
            change(self.elastic_energy_j),
            change(self.ground_energy_j),
        ]
    }
}

/// Records the detail fields of the step just taken. The engine's kinematics (body frames,
/// sites) are still those of the state at the start of the step: step1 computed them and
/// step2 only integrates. The energy rates are recomputed from exactly the inputs the step
/// used (ACT⁺, LCE⁺, STIM, VCE, FCE, FISO), so they are the ledger's numbers.
fn record_detail<P: PhysicsModel>(
    model: &GaitModel<P>,
    sim: &GaitSim<'_, P>,
    energy_before_j: f64,
    tr: &mut Trajectory,
) {
    let rep = sim.last_step();
    let frames = sim.body_frames();
    tr.com
        .push(planar::whole_body_com(&frames, model.physics().inertia()));
    tr.body_origin.push(frames.origin);
    tr.sites.push(std::array::from_fn(|s| sim.body().site(s)));
    tr.vce.push(rep.vce);
    let after = sim.state();
    tr.energy_rates.push(std::array::from_fn(|i| {
        let p = model.muscle(i);
        let state = metab_muscle::MuscleState::new(after.act[i], after.lce[i]);
        let e = metab_muscle::energy_state(
            p,
            &state,
            rep.stim[i],
            rep.vce[i],
            rep.force_n[i],
            rep.fiso[i],
        );
        model.muscle_energy(i).rates(&e)
    }));
    tr.cumulative_energy_j.push(energy_before_j);
}

/// Vertical ground force on a foot above which the foot counts as on the ground, N (about
/// 1.4 % of body weight: above the contact law's tiny force at a grazing touch).
pub const FOOT_CONTACT_FORCE_N: f64 = 10.0;

/// Vertical force on one heel/toe point above which it counts as loaded (for
/// [`Outcome::foot_slip_m`]), N.
pub const POINT_LOADED_N: f64 = 5.0;

/// Foot events of the first step (right heel strike to left heel strike): when the
/// right (leading) foot first bears weight, and the left foot's toe-off, which ends the
/// double support that opens the step, and its touchdown, the next loading. For a step as
/// defined the heel strike is at the start and the touchdown at the end.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FootEvents {
    /// The first time the right foot's vertical ground force reached
    /// [`FOOT_CONTACT_FORCE_N`], s (`None`: not within the first step).
    #[serde(default)]
    pub heel_strike_s: Option<f64>,
    /// Toe-off: the first time the left foot's vertical ground force fell below
    /// [`FOOT_CONTACT_FORCE_N`] after it had borne more, s (`None`: the foot never left
    /// the ground, or never bore weight before its touchdown: no double support).
    pub liftoff_s: Option<f64>,
    /// Touchdown: the first time after toe-off, within the first step, that the force rose
    /// above it again, s (`None`: no touchdown before the step's end).
    pub touchdown_s: Option<f64>,
}

/// Follows the feet over a run: [`FootEvents`] of the first step, the foot slip, and the
/// vertical ground reaction force's peak and excess over a limit.
struct FootTracker {
    events: FootEvents,
    /// Body weight, N.
    weight_n: f64,
    /// Limit of the vertical GRF for [`Outcome::grf_excess_bw_s`], N.
    grf_limit_n: f64,
    peak_grf_n: f64,
    grf_excess_n_s: f64,
    /// The left foot has borne weight (the double support that opens the step).
    left_loaded_once: bool,
    slip_m: f64,
    /// Horizontal positions of the four heel/toe points after the last step, m.
    x: [f64; 4],
}

impl FootTracker {
    fn new(x: [f64; 4], weight_n: f64, grf_limit_bw: f64) -> Self {
        FootTracker {
            events: FootEvents::default(),
            weight_n,
            grf_limit_n: grf_limit_bw * weight_n,
            peak_grf_n: 0.0,
            grf_excess_n_s: 0.0,
            left_loaded_once: false,
            slip_m: 0.0,
            x,
        }
    }

    /// One step of `h` seconds taken, ending at `t`: its ground forces `[x, z]` per point
    /// (heel_r, toe_r, heel_l, toe_l) and the points' horizontal positions; `first_step`
    /// while `t` is within the first step.
    fn observe(&mut self, t: f64, h: f64, first_step: bool, force: &[[f64; 2]; 4], x: &[f64; 4]) {
        let fz = force[0][1] + force[1][1] + force[2][1] + force[3][1];
        if fz > self.peak_grf_n {
            self.peak_grf_n = fz;
        }
        if fz > self.grf_limit_n {
            self.grf_excess_n_s += (fz - self.grf_limit_n) * h;
        }
        for k in 0..4 {
            if force[k][1] > POINT_LOADED_N {
                self.slip_m += (x[k] - self.x[k]).abs();
            }
        }
        self.x = *x;
        if !first_step {
            return;
        }
        let e = &mut self.events;
        if e.heel_strike_s.is_none() && force[0][1] + force[1][1] >= FOOT_CONTACT_FORCE_N {
            e.heel_strike_s = Some(t);
        }
        if e.touchdown_s.is_none() {
            let loaded = force[2][1] + force[3][1] >= FOOT_CONTACT_FORCE_N;
            match (e.liftoff_s, self.left_loaded_once) {
                (None, false) => self.left_loaded_once = loaded,
                (None, true) if !loaded => e.liftoff_s = Some(t),
                (Some(_), _) if loaded => e.touchdown_s = Some(t),
                _ => {}
            }
        }
    }
}

/// The fastest mean forward speed, m/s, of a run that is reported (faster than any
/// sprinter: a faster "walk" diverged).
pub const MAX_SPEED_M_PER_S: f64 = 15.0;
/// The fastest root (pelvis) speed, m/s, at the end of a run that is reported.
pub const MAX_ROOT_SPEED_M_PER_S: f64 = 50.0;

/// A run's verdict before its numbers are reported (issue #17, item 4): metabolic energy
/// is heat plus work and cannot be negative over a movement, and every number must be
/// finite; a run that breaks this diverged (initial velocities far outside walking, a
/// timestep too long for them).
fn check_physical(
    energy_j: f64,
    distance_m: f64,
    duration_s: f64,
    last: &GaitState,
    init: &GaitState,
) -> Result<(), GaitError> {
    let finite = energy_j.is_finite()
        && distance_m.is_finite()
        && duration_s.is_finite()
        && last.qpos.iter().chain(&last.qvel).all(|v| v.is_finite());
    // a state that leaves the physical range (issue #26, item 6: a 1000 s timestep
    // "walked" at -3497 m/s) is as much a divergence as a non-finite one
    let speed = if duration_s > 0.0 {
        distance_m / duration_s
    } else {
        0.0
    };
    let root_v = last.qvel[0].hypot(last.qvel[1]);
    if finite && !(speed.abs() <= MAX_SPEED_M_PER_S && root_v <= MAX_ROOT_SPEED_M_PER_S) {
        return Err(GaitError::NonPhysical(format!(
            "the body moved at {speed:.4e} m/s on average and ends at {root_v:.4e} m/s, \
             outside the physical range (|mean speed| <= {MAX_SPEED_M_PER_S} m/s, root speed \
             <= {MAX_ROOT_SPEED_M_PER_S} m/s): the simulation diverged (a timestep too long, \
             an initial state far from walking); no metabolic rate is reported"
        )));
    }
    if finite && energy_j >= 0.0 {
        return Ok(());
    }
    let fastest = init.qvel[2..].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    Err(GaitError::NonPhysical(format!(
        "whole-body metabolic energy {energy_j:.4e} J over {duration_s:.3} s{}; no metabolic \
         rate is reported. Check the initial state: root velocity [{:.3}, {:.3}] m/s, \
         fastest joint {fastest:.3} rad/s",
        if finite {
            " is negative"
        } else {
            ", or the state, is not finite"
        },
        init.qvel[0],
        init.qvel[1],
    )))
}

/// Simulates `params` on `model`: initial state (Winter at right heel strike unless given),
/// the block excitations, for one step or `opts.duration_s`.
///
/// Falls and non-foot ground contact are reported in the [`Outcome`]; a fall stops the run
/// if `opts.stop_on_fall`.
///
/// # Errors
/// Invalid parameters or options, and [`GaitError::Muscle`] / [`GaitError::Physics`] if
/// the simulation fails (a muscle solve that does not converge, MuJoCo bad-number warnings:
/// divergence).
pub fn simulate<P: PhysicsModel>(
    model: &GaitModel<P>,
    params: &StepParams,
    opts: &SimOptions,
) -> Result<Outcome, GaitError> {
    params.validate()?;
    opts.validate()?;
    let patterns = params.patterns()?;
    let init = initial_state(model, &params.initial, &patterns, params.stim_floor)?;
    let mut sim = GaitSim::new(model, &init)?;
    let h = model.timestep();
    let duration = opts.duration_s.unwrap_or(params.step_duration_s);
    let n_steps = (duration / h).round().max(1.0) as usize;
    let com0 = sim.com();
    let e0 = sim.mechanical_energy();
    let elastic0 = sim.elastic_energy();
    let ground0 = sim.ground_energy();
    let mut traj = opts.record.map(|_| Trajectory::default());
    let every = opts.record.map_or(1, |r| r.every);
    let detail = opts.record.is_some_and(|r| r.detail);
    let mut stim = [0.0; N_MUSCLES];
    let mut touch: Option<GroundTouch> = None;
    let mut fell = None;
    let (mut unconverged, mut max_it) = (0, 0);
    let mut steps = 0;
    let mut feet = FootTracker::new(
        std::array::from_fn(|k| sim.body().site(k)[0]),
        model.body_mass_kg() * planar::GRAVITY,
        opts.grf_limit_bw,
    );
    for n in 0..n_steps {
        let t = n as f64 * h;
        stim_at(
            &patterns,
            params.step_duration_s,
            params.stim_floor,
            t,
            &mut stim,
        );
        let record_now = traj.is_some() && n % every == 0;
        let before = if record_now { Some(sim.state()) } else { None };
        let energy_before = if record_now && detail {
            sim.ledger().whole_body_j()
        } else {
            0.0
        };
        sim.step(&stim)?;
        steps += 1;
        let rep = sim.last_step();
        if !rep.contact_converged {
            unconverged += 1;
        }
        max_it = max_it.max(rep.contact_iterations);
        if let (Some(tr), Some(s)) = (traj.as_mut(), before) {
            tr.push_basic(&s, rep);
            if detail {
                record_detail(model, &sim, energy_before, tr);
            }
        }
        let sites: [f64; 4] = std::array::from_fn(|k| sim.body().site(k)[0]);
        feet.observe(
            sim.time(),
            h,
            sim.time() <= params.step_duration_s,
            &rep.contact_force_n,
            &sites,
        );
        if touch.is_none() {
            for s in FIRST_NON_FOOT_SITE..SITES.len() {
                if sim.body().site(s)[1] < opts.non_foot_margin_m {
                    touch = Some(GroundTouch {
                        time_s: sim.time(),
                        site: SITES[s].to_string(),
                    });
                    break;
                }
            }
        }
        if fell.is_none() && sim.body().qpos()[Q_ROOT_Z] < opts.fall_hip_height_m {
            fell = Some(sim.time());
            if opts.stop_on_fall {
                break;
            }
        }
    }
    // Body frames lag qpos by one step after step2: bring them to the final state before
    // measuring the distance and the final mechanical energy.
    sim.sync_kinematics()?;
    let com1 = sim.com();
    let ledger = sim.ledger();
    let duration_s = ledger.time_s;
    let distance = com1[0] - com0[0];
    let body_mass = model.body_mass_kg();
    let energy = ledger.whole_body_j();
    check_physical(energy, distance, duration_s, &sim.state(), &init)?;
    let muscles = (0..N_MUSCLES)
        .map(|i| {
            let m = model.muscle_mass_kg(i);
            MuscleEnergyReport {
                name: muscle_name(i),
                mass_kg: m,
                energy: ledger.muscles[i],
                mean_rate_w_per_kg: ledger.muscles[i].total_j / (m * duration_s),
            }
        })
        .collect();
    Ok(Outcome {
        duration_s,
        distance_m: distance,
        mean_speed_m_per_s: distance / duration_s,
        metabolic_energy_j: energy,
        metabolic_rate_w_per_kg: energy / (body_mass * duration_s),
        cost_of_transport_j_per_kg_m: model.options().body.cost_of_transport(energy, distance),
        non_muscle_energy_j: ledger.non_muscle_j,
        muscles,
        muscle_work_j: ledger.muscle_work_j(),
        contact_work_j: ledger.contact_work_j,
        passive_work_j: ledger.passive_work_j,
        mechanical_energy_j: [e0, sim.mechanical_energy()],
        elastic_energy_j: [elastic0, sim.elastic_energy()],
        ground_energy_j: [ground0, sim.ground_energy()],
        non_foot_contact: touch,
        foot_events: feet.events,
        foot_slip_m: feet.slip_m,
        peak_vertical_grf_bw: feet.peak_grf_n / feet.weight_n,
        grf_excess_bw_s: feet.grf_excess_n_s / feet.weight_n,
        fell_at_s: fell,
        steps,
        contact_unconverged_steps: unconverged,
        contact_max_iterations: max_it,
        initial_state: init,
        final_state: sim.state(),
        ledger,
        trajectory: traj,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-built trace: 0.2 s at 1 BW, then 0.05 s at 2 BW (one foot), at h = 1 ms.
    #[test]
    fn foot_tracker_finds_the_grf_peak_and_its_excess_over_the_limit() {
        let weight = 700.0;
        let mut f = FootTracker::new([0.0; 4], weight, 1.4);
        let h = 1e-3;
        for n in 0..250 {
            let fz = if n < 200 { weight } else { 2.0 * weight };
            let force = [[0.0, fz / 2.0], [0.0, fz / 2.0], [0.0, 0.0], [0.0, 0.0]];
            f.observe((n + 1) as f64 * h, h, true, &force, &[0.0; 4]);
        }
        assert!((f.peak_grf_n / weight - 2.0).abs() < 1e-12);
        // 50 steps of (2 − 1.4) BW × 1 ms
        assert!((f.grf_excess_n_s / weight - 0.03).abs() < 1e-12);
    }
}
