//! One simulation (like mjData): the physics state, the 16 muscle states and the energy
//! ledger, advanced by [`GaitSim::step`].
//!
//! One step of `h` seconds, in this order:
//! 1. `step1`: kinematics, bias forces; tendon lengths ℓ and velocities ℓ̇ of the muscle
//!    paths (`Σ coef·q`, `Σ coef·q̇`, see [`crate::mj`]);
//! 2. per muscle: LMTU⁺ = lmtu0 + (ℓ + h·ℓ̇) (the musculotendon length predicted for the end
//!    of the step); then the implicit update of ACT and LCE of all 16 muscles in lockstep
//!    ([`metab_muscle::MuscleLanes::step`]: backward Euler, each solve started from its
//!    muscle's extrapolated CE velocity, tolerance [`crate::GaitOptions::implicit`]), and
//!    the tendon forces F = F_SEE(LMTU⁺ − LCE⁺), which act on the skeleton with the moment
//!    arms of the paths;
//! 3. passive joint moments and the contact forces (velocity-implicit, see
//!    [`crate::contact`]) into the applied generalised forces;
//! 4. per muscle energy rates from the same VCE, FCE, FISO the update used, into the ledger;
//! 5. `step2`: accelerations and semi-implicit Euler integration;
//! 6. mechanical work of muscles, contact and passive moments over the step, with the
//!    mid-step velocity `(q̇ + q̇⁺)/2`.

use metab_energy::{LaneRates, LaneStates};
use metab_muscle::{LaneOutput, MuscleState, StepMemo};
use serde::{Deserialize, Serialize};

use crate::contact::{solve_implicit, MAX_POINTS};
use crate::error::GaitError;
use crate::model::{ContactKind, GaitModel};
use crate::names::{mirror_muscle, muscle_name, NQ, N_MUSCLES, Q_LEFT, Q_RIGHT};
use crate::physics::{PhysicsModel, PlanarBody, CONTACT_SITE_BODY};
use crate::planar::{self, Frames};

/// The full state of a simulation at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GaitState {
    /// Time, s.
    pub time: f64,
    /// Generalised positions (`names::JOINTS` order), m and rad.
    pub qpos: [f64; NQ],
    /// Generalised velocities, m/s and rad/s.
    pub qvel: [f64; NQ],
    /// Active state ACT of each muscle (model order).
    pub act: [f64; N_MUSCLES],
    /// CE length LCE of each muscle, m.
    pub lce: [f64; N_MUSCLES],
}

/// The state with left and right swapped: leg joint angles and velocities, and muscle
/// states. Root x, hip height and trunk are unchanged (positions stay relative to the hip:
/// compare mirrored states without `qpos[0]`, the absolute forward position). For the
/// optimiser's periodicity term: a symmetric gait's state at left heel strike is the
/// mirror of its state at right heel strike.
pub fn mirror(s: &GaitState) -> GaitState {
    let mut m = *s;
    for k in 0..3 {
        m.qpos[Q_RIGHT + k] = s.qpos[Q_LEFT + k];
        m.qpos[Q_LEFT + k] = s.qpos[Q_RIGHT + k];
        m.qvel[Q_RIGHT + k] = s.qvel[Q_LEFT + k];
        m.qvel[Q_LEFT + k] = s.qvel[Q_RIGHT + k];
    }
    for i in 0..N_MUSCLES {
        m.act[i] = s.act[mirror_muscle(i)];
        m.lce[i] = s.lce[mirror_muscle(i)];
    }
    m
}

/// Energy of one muscle accumulated over a simulation, J (UMB03 terms; `total_j` =
/// heat + CE work, with the resting floor applied as the energy model does).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MuscleLedger {
    /// Activation heat, J.
    pub activation_heat_j: f64,
    /// Maintenance heat, J.
    pub maintenance_heat_j: f64,
    /// Shortening/lengthening heat, J.
    pub sl_heat_j: f64,
    /// CE work `Σ −FCE·VCE·h`, J (positive while shortening).
    pub ce_work_j: f64,
    /// Total metabolic energy, J.
    pub total_j: f64,
    /// Work of the musculotendon force on the skeleton, `Σ F·(−ΔLMTU)`, J.
    pub mtu_work_j: f64,
}

/// Energy accumulated over a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EnergyLedger {
    /// Per muscle (model order).
    pub muscles: [MuscleLedger; N_MUSCLES],
    /// Non-muscle tissue, `1.2 W/kg × (body mass − Σ muscle masses) × t`, J.
    pub non_muscle_j: f64,
    /// Work of the ground contact forces on the skeleton, J.
    pub contact_work_j: f64,
    /// Work of the passive joint moments, J.
    pub passive_work_j: f64,
    /// Simulated time accumulated, s.
    pub time_s: f64,
}

impl EnergyLedger {
    /// Metabolic energy of the 16 muscles, J.
    pub fn muscles_j(&self) -> f64 {
        self.muscles.iter().map(|m| m.total_j).sum()
    }
    /// Whole-body metabolic energy: muscles + non-muscle tissue, J.
    pub fn whole_body_j(&self) -> f64 {
        self.muscles_j() + self.non_muscle_j
    }
    /// Work of all musculotendon forces on the skeleton, J.
    pub fn muscle_work_j(&self) -> f64 {
        self.muscles.iter().map(|m| m.mtu_work_j).sum()
    }
}

/// The per-muscle terms of [`MuscleLedger`], one array per term, J.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct MuscleLedgerLanes {
    activation_heat_j: [f64; N_MUSCLES],
    maintenance_heat_j: [f64; N_MUSCLES],
    sl_heat_j: [f64; N_MUSCLES],
    ce_work_j: [f64; N_MUSCLES],
    total_j: [f64; N_MUSCLES],
    mtu_work_j: [f64; N_MUSCLES],
}

/// What happened in the last step (for recording and inspection).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepReport {
    /// STIM of each muscle over the step.
    pub stim: [f64; N_MUSCLES],
    /// Musculotendon (SEE = CE) force of each muscle, N.
    pub force_n: [f64; N_MUSCLES],
    /// CE velocity of each muscle, m/s.
    pub vce: [f64; N_MUSCLES],
    /// FISO of each muscle.
    pub fiso: [f64; N_MUSCLES],
    /// Metabolic rate of each muscle, W.
    pub muscle_rate_w: [f64; N_MUSCLES],
    /// Whole-body metabolic rate, W.
    pub whole_body_rate_w: f64,
    /// Ground force `[x, z]` on each contact point (heel_r, toe_r, heel_l, toe_l), N.
    pub contact_force_n: [[f64; 2]; 4],
    /// Newton iterations of the contact solve (0 if no point touched).
    pub contact_iterations: usize,
    /// Whether the contact solve met its tolerance (true if no point touched).
    pub contact_converged: bool,
}

/// What drives the musculotendon forces in a step.
#[derive(Clone, Copy)]
enum Drive<'a> {
    /// The Hill muscles, with these excitations.
    Muscles(&'a [f64; N_MUSCLES]),
    /// Given forces, N (no muscle update, no energy).
    Forces(&'a [f64; N_MUSCLES]),
}

/// A running simulation of a [`GaitModel`].
pub struct GaitSim<'m, P: PhysicsModel = crate::mj::MjPhysics> {
    model: &'m GaitModel<P>,
    body: P::Body,
    muscles: [MuscleState; N_MUSCLES],
    /// The ledger's whole-body terms (its `muscles` are kept in `muscle_j`).
    ledger: EnergyLedger,
    /// The per-muscle terms of the ledger, by term (sums over all muscles at once).
    muscle_j: MuscleLedgerLanes,
    last: StepReport,
    /// Contact forces of each point in the last two steps (zero when it was off the
    /// ground), to start the next solve.
    contact_warm: [[[f64; 2]; 4]; 2],
    /// Per muscle: last VCE (the next CE-length guess) and the activation decay factor.
    memo: [StepMemo; N_MUSCLES],
    /// The muscles' outputs of the last step (written over by each step, not built anew).
    muscle_out: LaneOutput<N_MUSCLES>,
}

impl<'m, P: PhysicsModel> GaitSim<'m, P> {
    /// A simulation at `state`: the physics state is set and the muscle states taken as
    /// given.
    ///
    /// # Errors
    /// [`GaitError::Physics`] if the engine rejects the state, [`GaitError::InvalidParams`]
    /// for a non-finite state or non-positive ACT/LCE.
    pub fn new(model: &'m GaitModel<P>, state: &GaitState) -> Result<Self, GaitError> {
        if state
            .qpos
            .iter()
            .chain(&state.qvel)
            .chain(&state.act)
            .chain(&state.lce)
            .any(|x| !x.is_finite())
            || state.act.iter().chain(&state.lce).any(|&x| x <= 0.0)
        {
            return Err(GaitError::InvalidParams(
                "initial state must be finite with ACT, LCE > 0".into(),
            ));
        }
        let mut body = model.physics().new_body()?;
        body.set_state(state.time, &state.qpos, &state.qvel)?;
        let mut muscles = [MuscleState::new(0.01, 0.1); N_MUSCLES];
        for i in 0..N_MUSCLES {
            muscles[i] = MuscleState::new(state.act[i], state.lce[i]);
        }
        Ok(GaitSim {
            model,
            body,
            muscles,
            ledger: EnergyLedger::default(),
            muscle_j: MuscleLedgerLanes::default(),
            last: StepReport::default(),
            contact_warm: [[[0.0; 2]; 4]; 2],
            memo: [StepMemo::default(); N_MUSCLES],
            muscle_out: LaneOutput::default(),
        })
    }

    /// The model.
    pub fn model(&self) -> &'m GaitModel<P> {
        self.model
    }
    /// The physics state.
    pub fn body(&self) -> &P::Body {
        &self.body
    }
    /// The energy ledger so far.
    pub fn ledger(&self) -> EnergyLedger {
        let mut l = self.ledger;
        let m = &self.muscle_j;
        for i in 0..N_MUSCLES {
            l.muscles[i] = MuscleLedger {
                activation_heat_j: m.activation_heat_j[i],
                maintenance_heat_j: m.maintenance_heat_j[i],
                sl_heat_j: m.sl_heat_j[i],
                ce_work_j: m.ce_work_j[i],
                total_j: m.total_j[i],
                mtu_work_j: m.mtu_work_j[i],
            };
        }
        l
    }
    /// The last step's report.
    pub fn last_step(&self) -> &StepReport {
        &self.last
    }
    /// Simulation time, s.
    pub fn time(&self) -> f64 {
        self.body.time()
    }

    /// The current state.
    pub fn state(&self) -> GaitState {
        let mut s = GaitState {
            time: self.body.time(),
            qpos: [0.0; NQ],
            qvel: [0.0; NQ],
            act: [0.0; N_MUSCLES],
            lce: [0.0; N_MUSCLES],
        };
        s.qpos.copy_from_slice(self.body.qpos());
        s.qvel.copy_from_slice(self.body.qvel());
        for i in 0..N_MUSCLES {
            s.act[i] = self.muscles[i].act;
            s.lce[i] = self.muscles[i].lce;
        }
        s
    }

    /// Body frames of the current state.
    pub fn body_frames(&self) -> Frames {
        self.body.frames()
    }

    /// Mechanical energy of the skeleton: kinetic + gravitational potential, J.
    pub fn mechanical_energy(&self) -> f64 {
        let fr = self.body.frames();
        let inertia = self.model.physics().inertia();
        let m = planar::mass_matrix(&fr, inertia);
        planar::kinetic_energy(&m, self.body.qvel()) + planar::potential_energy(&fr, inertia)
    }

    /// Elastic energy stored in the body, J: the passive joint limits
    /// ([`crate::passive::PassiveJoints::potential`]) and the 16 series elastic elements
    /// (`LSEE = LMTU − LCE`, [`metab_muscle::see::see_energy`]). With
    /// [`Self::mechanical_energy`] it is what a periodic step must give back: a step can
    /// borrow from a wound-up joint limit or a stretched tendon as from its kinetic energy.
    pub fn elastic_energy(&self) -> f64 {
        let q = self.body.qpos();
        let model = self.model;
        let tendons: f64 = (0..N_MUSCLES)
            .map(|i| {
                let p = model.muscle(i);
                let lsee = model.lmtu(i, q) - self.muscles[i].lce;
                metab_muscle::see::see_energy(p.k_see(), p.lslack(), lsee)
            })
            .sum();
        model.options().passive.potential(q) + tendons
    }

    /// Elastic energy stored in the ground under the four heel/toe points, J
    /// ([`crate::contact::ContactParams::potential`]), with the explicit contact law; 0 with
    /// MuJoCo's own contacts (whose soft-constraint energy MuJoCo 2.2 does not report).
    /// Like [`Self::elastic_energy`], a store a step can borrow from: a step that starts
    /// with its stance foot pressed 3 cm into the ground has 20 J to spend.
    pub fn ground_energy(&self) -> f64 {
        let opts = self.model.options();
        if opts.contact_kind != ContactKind::Explicit {
            return 0.0;
        }
        (0..4)
            .map(|k| opts.contact.potential(self.body.site(k)[1]))
            .sum()
    }

    /// Whole-body centre of mass `[x, z]`, m.
    pub fn com(&self) -> [f64; 2] {
        planar::whole_body_com(&self.body.frames(), self.model.physics().inertia())
    }

    /// Recomputes the engine's position- and velocity-dependent quantities (body frames,
    /// sites, centre of mass) for the current state. After [`GaitSim::step`] they still
    /// describe the start of that step (MuJoCo's `mj_step2` integrates `qpos` but computes
    /// kinematics only in the next `mj_step1`); call this before reading them at the end of
    /// a run.
    ///
    /// # Errors
    /// [`GaitError::Physics`] on an engine error.
    pub fn sync_kinematics(&mut self) -> Result<(), GaitError> {
        let mut qpos = [0.0; NQ];
        let mut qvel = [0.0; NQ];
        qpos.copy_from_slice(self.body.qpos());
        qvel.copy_from_slice(self.body.qvel());
        let time = self.body.time();
        self.body.set_state(time, &qpos, &qvel)
    }

    /// Advances one timestep with excitations `stim` (STIM of each muscle, held over the
    /// step). See the module docs for the order of operations.
    ///
    /// # Errors
    /// [`GaitError::Muscle`] if a muscle update fails (e.g. the implicit solve does not
    /// converge), [`GaitError::Physics`] on an engine error or warning (bad numbers:
    /// divergence).
    pub fn step(&mut self, stim: &[f64; N_MUSCLES]) -> Result<(), GaitError> {
        self.step_with_torques(stim, &[0.0; NQ])
    }

    /// [`GaitSim::step`] with extra generalised forces `extra` (N, N·m) applied over the
    /// step on top of muscles, passive moments and contact (e.g. a tracking controller
    /// for tests, or residual actuators). Their work is not in the ledger.
    ///
    /// # Errors
    /// As [`GaitSim::step`].
    pub fn step_with_torques(
        &mut self,
        stim: &[f64; N_MUSCLES],
        extra: &[f64; NQ],
    ) -> Result<(), GaitError> {
        self.step_impl(Drive::Muscles(stim), extra)
    }

    /// A step of the skeleton alone: the muscles are not updated and no energy is
    /// booked; `forces` (N) are applied as the 16 musculotendon forces. Passive moments and
    /// contact as in [`GaitSim::step`]. For benchmarks (the "bare" gait model) and tests.
    ///
    /// # Errors
    /// As [`GaitSim::step`].
    pub fn step_skeleton(&mut self, forces: &[f64; N_MUSCLES]) -> Result<(), GaitError> {
        self.step_impl(Drive::Forces(forces), &[0.0; NQ])
    }

    fn step_impl(&mut self, drive: Drive<'_>, extra: &[f64; NQ]) -> Result<(), GaitError> {
        let model = self.model;
        let h = model.timestep();
        let opts = model.options();
        self.body.step1()?;
        let mut q = [0.0; NQ];
        let mut v = [0.0; NQ];
        q.copy_from_slice(self.body.qpos());
        v.copy_from_slice(self.body.qvel());
        let paths = model.paths();
        let lmtu0 = model.physics().lmtu0();

        // muscles
        let mut rep = StepReport {
            contact_converged: true,
            ..StepReport::default()
        };
        let mut tau_act = [0.0; NQ];
        let mut whole_w = 0.0;
        let stim = match drive {
            Drive::Muscles(stim) => stim,
            Drive::Forces(forces) => {
                for i in 0..N_MUSCLES {
                    self.body.set_muscle_force(i, forces[i]);
                    rep.force_n[i] = forces[i];
                    paths.sub_force(i, forces[i], &mut tau_act);
                }
                &[0.0; N_MUSCLES]
            }
        };
        rep.stim = *stim;
        let run_muscles = matches!(drive, Drive::Muscles(_));
        if run_muscles {
            // the musculotendon lengths predicted for the end of the step, then all 16
            // CE-length solves in lockstep, each started from its last CE velocities
            let mut lmtu_next = [0.0; N_MUSCLES];
            self.body.predicted_tendon_lengths(h, &mut lmtu_next);
            for i in 0..N_MUSCLES {
                lmtu_next[i] += lmtu0[i];
            }
            let out = &mut self.muscle_out;
            model
                .muscles()
                .step(
                    &mut self.muscles,
                    &lmtu_next,
                    stim,
                    h,
                    &opts.implicit,
                    &mut self.memo,
                    out,
                )
                .map_err(|(i, e)| GaitError::Muscle {
                    muscle: muscle_name(i),
                    what: format!("at t = {:.4} s: {e}", self.body.time()),
                })?;
            for i in 0..N_MUSCLES {
                let f = out.fce[i];
                self.body.set_muscle_force(i, f);
                paths.sub_force(i, f, &mut tau_act);
            }
            let es = LaneStates {
                stim,
                act: &out.act,
                lce: &out.lce,
                lce_opt: model.muscle_lce_opt(),
                vce: &out.vce,
                fce: &out.fce,
                fiso: &out.fiso,
                // The gait's muscles have no parallel elastic element.
                fpe: None,
            };
            let mut r = LaneRates::default();
            model.muscle_energies().rates(&es, &mut r);
            let (mass, mass_h) = (model.muscle_masses_kg(), model.muscle_mass_h());
            let m = &mut self.muscle_j;
            for i in 0..N_MUSCLES {
                m.activation_heat_j[i] += r.activation_heat[i] * mass_h[i];
                m.maintenance_heat_j[i] += r.maintenance_heat[i] * mass_h[i];
                m.sl_heat_j[i] += r.sl_heat[i] * mass_h[i];
                m.ce_work_j[i] += r.work_rate[i] * mass_h[i];
                m.total_j[i] += r.total[i] * mass_h[i];
                rep.muscle_rate_w[i] = r.total[i] * mass[i];
            }
            for w in rep.muscle_rate_w {
                whole_w += w;
            }
            rep.force_n = out.fce;
            rep.vce = out.vce;
            rep.fiso = out.fiso;
        }
        if run_muscles {
            let non_muscle_w = opts.body.non_muscle_rate_w_per_kg
                * (opts.body.body_mass_kg - model.total_muscle_mass_kg());
            self.ledger.non_muscle_j += non_muscle_w * h;
            rep.whole_body_rate_w = whole_w + non_muscle_w;
        }

        // passive joint moments
        let mut tau_p = [0.0; NQ];
        opts.passive.moments(&q, &v, &mut tau_p);
        for j in 0..NQ {
            tau_act[j] += extra[j];
        }

        // contact
        let mut tau_c = [0.0; NQ];
        let mut jac = [([0.0; NQ], [0.0; NQ]); 4];
        if opts.contact_kind == ContactKind::Explicit {
            self.contact(h, &q, &v, &tau_act, &tau_p, &mut tau_c, &mut jac, &mut rep)?;
        }
        {
            let applied = self.body.applied_mut();
            for j in 0..NQ {
                applied[j] = tau_p[j] + tau_c[j] + extra[j];
            }
        }
        self.body.step2()?;

        // mechanical work over the step, mid-step velocities
        let v1 = self.body.qvel();
        let mut vm = [0.0; NQ];
        for j in 0..NQ {
            vm[j] = 0.5 * (v[j] + v1[j]);
        }
        let q1 = self.body.qpos();
        for i in 0..N_MUSCLES {
            let dl = paths.dot_diff(i, q1, &q);
            self.muscle_j.mtu_work_j[i] -= rep.force_n[i] * dl;
        }
        let dot = |a: &[f64; NQ]| -> f64 { (0..NQ).map(|j| a[j] * vm[j]).sum::<f64>() * h };
        self.ledger.passive_work_j += dot(&tau_p);
        self.ledger.contact_work_j += dot(&tau_c);
        if opts.contact_kind == ContactKind::Mujoco {
            rep.contact_force_n = self.body.engine_contact_forces();
        }
        self.ledger.time_s += h;
        self.last = rep;
        Ok(())
    }

    /// Explicit contact law, velocity-implicit: fills `tau_c` (generalised contact forces),
    /// the point Jacobians and the report's forces.
    #[allow(clippy::too_many_arguments)]
    fn contact(
        &mut self,
        h: f64,
        _q: &[f64; NQ],
        v: &[f64; NQ],
        tau_act: &[f64; NQ],
        tau_p: &[f64; NQ],
        tau_c: &mut [f64; NQ],
        jac: &mut [([f64; NQ], [f64; NQ]); 4],
        rep: &mut StepReport,
    ) -> Result<(), GaitError> {
        let cp = &self.model.options().contact;
        let fr: Frames = self.body.frames();
        let mut y = [0.0; MAX_POINTS];
        let mut pd = [[0.0; 2]; MAX_POINTS];
        let mut active = [0usize; MAX_POINTS];
        let mut na = 0;
        for k in 0..4 {
            let p = self.body.site(k);
            jac[k] = planar::point_jacobian(&fr, CONTACT_SITE_BODY[k], p);
            let (jx, jz) = &jac[k];
            pd[k] = [
                (0..NQ).map(|j| jx[j] * v[j]).sum(),
                (0..NQ).map(|j| jz[j] * v[j]).sum(),
            ];
            y[k] = p[1];
            if cp.implicit && p[1] < 0.0 {
                active[na] = k;
                na += 1;
            } else {
                // explicit (above the ground only the 1 N/m term acts)
                let f = cp.point_force(p[1], pd[k][0], pd[k][1]);
                rep.contact_force_n[k] = [f.fx, f.fy];
                self.contact_warm[1][k] = [0.0, 0.0];
                self.contact_warm[0][k] = [0.0, 0.0];
            }
        }
        if na > 0 {
            let inertia = self.model.physics().inertia();
            let m = planar::mass_matrix(&fr, inertia);
            let fac = planar::ltdl(&m)
                .ok_or_else(|| GaitError::Physics("mass matrix not positive definite".into()))?;
            // free end-of-step velocities: all forces but the active contacts
            let bias = self.body.bias();
            let mut a0 = [0.0; NQ];
            for j in 0..NQ {
                a0[j] = tau_act[j] + tau_p[j] - bias[j];
            }
            for k in 0..4 {
                if !active[..na].contains(&k) {
                    let (jx, jz) = &jac[k];
                    let f = rep.contact_force_n[k];
                    for j in 0..NQ {
                        a0[j] += jx[j] * f[0] + jz[j] * f[1];
                    }
                }
            }
            planar::ltdl_solve(&fac, &mut a0);
            // W = L⁻ᵀ·Jᵀ for the active rows, A = J·M⁻¹·Jᵀ = Wᵀ·D⁻¹·W
            let n = 2 * na;
            let mut wrows = [[0.0; NQ]; 2 * MAX_POINTS];
            let mut u_free = [0.0; 2 * MAX_POINTS];
            let mut ya = [0.0; MAX_POINTS];
            for (a, &k) in active[..na].iter().enumerate() {
                let (jx, jz) = &jac[k];
                wrows[2 * a] = *jx;
                wrows[2 * a + 1] = *jz;
                u_free[2 * a] = (0..NQ).map(|j| jx[j] * (v[j] + h * a0[j])).sum();
                u_free[2 * a + 1] = (0..NQ).map(|j| jz[j] * (v[j] + h * a0[j])).sum();
                ya[a] = y[k];
            }
            for row in wrows.iter_mut().take(n) {
                planar::ltdl_solve_lt(&fac, row);
            }
            let mut inv_d = [0.0; NQ];
            for k in 0..NQ {
                inv_d[k] = 1.0 / fac[k * NQ + k];
            }
            let mut amat = [0.0; 4 * MAX_POINTS * MAX_POINTS];
            for r in 0..n {
                let wr = &wrows[r];
                let mut sr = [0.0; NQ];
                for k in 0..NQ {
                    sr[k] = wr[k] * inv_d[k];
                }
                for c in r..n {
                    let s: f64 = (0..NQ).map(|k| sr[k] * wrows[c][k]).sum();
                    amat[r * n + c] = s;
                    amat[c * n + r] = s;
                }
            }
            let mut f = [0.0; 2 * MAX_POINTS];
            for (a, &k) in active[..na].iter().enumerate() {
                let (w, w_prev) = (self.contact_warm[0][k], self.contact_warm[1][k]);
                let start = if w[1] > 0.0 && w_prev[1] > 0.0 {
                    // on the ground for two steps: extrapolate
                    [2.0 * w[0] - w_prev[0], 2.0 * w[1] - w_prev[1]]
                } else if w[1] > 0.0 {
                    w
                } else {
                    let e = cp.point_force(y[k], pd[k][0], pd[k][1]);
                    [e.fx, e.fy]
                };
                f[2 * a] = start[0];
                f[2 * a + 1] = start[1];
            }
            let mut u = [0.0; 2 * MAX_POINTS];
            let info = solve_implicit(cp, na, &ya, &u_free, &amat, h, &mut f, &mut u);
            rep.contact_iterations = info.iterations;
            rep.contact_converged = info.converged;
            for (a, &k) in active[..na].iter().enumerate() {
                rep.contact_force_n[k] = [f[2 * a], f[2 * a + 1]];
                self.contact_warm[1][k] = self.contact_warm[0][k];
                self.contact_warm[0][k] = rep.contact_force_n[k];
            }
        }
        for k in 0..4 {
            let (jx, jz) = &jac[k];
            let f = rep.contact_force_n[k];
            for j in 0..NQ {
                tau_c[j] += jx[j] * f[0] + jz[j] * f[1];
            }
        }
        Ok(())
    }
}
