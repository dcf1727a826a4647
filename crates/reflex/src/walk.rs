//! A closed-loop walk: the reflex controller driving the gait model step by step, with
//! optional trunk pushes, until the duration is reached or the model falls.
//!
//! * **Fall**: the whole-body centre of mass below [`WalkOptions::fall_com_fraction`] of its
//!   start height (SCONE's `MeasureGait10` criterion), anything but the feet on the ground
//!   (hip, head or a knee within [`WalkOptions::non_foot_margin_m`] of it), or a simulation
//!   that fails (a muscle solve or the engine diverging). A fall ends the run and is
//!   reported, never raised.
//! * **Heel strike**: a foot's vertical ground force (heel + toe) rises to
//!   [`LOADED_FOOT_BW`] of body weight after it was below that for at least
//!   [`MIN_SWING_S`]; each is a step. Step times are the intervals between successive
//!   strikes (of alternating feet).
//! * **Push** `T:IMPULSE`: a constant horizontal force `IMPULSE / PUSH_DURATION_S` on the
//!   trunk's centre of mass over [`PUSH_DURATION_S`] from `T`, positive forward, applied as
//!   the generalised forces `Jᵀ·F` of that point.
//!
//! Along the run a [`Mark`] (time, centre of mass, cumulative whole-body energy) is kept
//! at each heel strike and at [`WalkOptions::settle_s`], so the walk's windows (after the
//! first two steps for the objective, after the settling time for the reported speed and
//! cost) are exact differences of the ledger, not re-integrations.

use metab_gait::metrics::LOADED_FOOT_BW;
use metab_gait::names::{NQ, N_MUSCLES};
use metab_gait::params::RecordOptions;
use metab_gait::physics::{PhysicsModel, PlanarBody, FIRST_NON_FOOT_SITE, SITES};
use metab_gait::planar::{point_jacobian, GRAVITY};
use metab_gait::{GaitModel, GaitSim, GaitState, Trajectory};
use serde::{Deserialize, Serialize};

use crate::controller::{BodySensors, ReflexRuntime};
use crate::error::ReflexError;
use crate::params::ReflexController;
use crate::phase::GaitPhase;

/// How long a push lasts, s (the 0.1 s; SCONE's tutorials push for 0.1 s too).
pub const PUSH_DURATION_S: f64 = 0.1;

/// A foot must have been unloaded this long before its next loading counts as a heel
/// strike, s (debounces the contact's brief unloadings within a stance).
pub const MIN_SWING_S: f64 = 0.1;

/// A horizontal impulse on the trunk's centre of mass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Push {
    /// Start, s.
    pub t_s: f64,
    /// Impulse, N·s, positive forward (spread evenly over [`PUSH_DURATION_S`]).
    pub impulse_ns: f64,
}

impl std::str::FromStr for Push {
    type Err = ReflexError;

    /// Parses `T:IMPULSE` (s and N·s, e.g. `4.2:-10`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = |what: &str| ReflexError::invalid("push", format!("`{s}`: {what}"));
        let (t, j) = s
            .split_once(':')
            .ok_or_else(|| bad("expected T:IMPULSE, e.g. 4.2:10 (s : N·s)"))?;
        let num = |x: &str, name: &str| {
            x.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(&format!("{name} `{x}` is not a finite number")))
        };
        let p = Push {
            t_s: num(t, "time")?,
            impulse_ns: num(j, "impulse")?,
        };
        if p.t_s < 0.0 {
            return Err(bad("the time must not be negative"));
        }
        Ok(p)
    }
}

impl Push {
    /// The horizontal force of this push at time `t`, N (0 outside its window).
    pub fn force_at(&self, t: f64) -> f64 {
        if t >= self.t_s && t < self.t_s + PUSH_DURATION_S {
            self.impulse_ns / PUSH_DURATION_S
        } else {
            0.0
        }
    }
}

/// Options of a closed-loop walk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkOptions {
    /// Simulated time, s.
    pub duration_s: f64,
    /// Pushes on the trunk.
    pub pushes: Vec<Push>,
    /// The reported speed, cost and gait are taken after this time, s (the start-up from
    /// the initial state is not walking yet). Default 3.
    pub settle_s: f64,
    /// The model has fallen when its centre of mass is below this fraction of its start
    /// height. Default 0.85 (SCONE).
    pub fall_com_fraction: f64,
    /// A hip, head or knee site lower than this touches the ground: a fall, m. Default
    /// 0.05.
    pub non_foot_margin_m: f64,
    /// Vertical GRF (both feet together) above which [`WalkOutcome::grf_excess_bw_s`]
    /// accumulates, body weights. Default 1.4.
    pub grf_limit_bw: f64,
    /// Record a trajectory (every `every`-th step; detail for run logs). Default none.
    pub record: Option<RecordOptions>,
}

impl Default for WalkOptions {
    fn default() -> Self {
        WalkOptions {
            duration_s: 10.0,
            pushes: Vec::new(),
            settle_s: 3.0,
            fall_com_fraction: 0.85,
            non_foot_margin_m: 0.05,
            grf_limit_bw: metab_gait::DEFAULT_GRF_LIMIT_BW,
            record: None,
        }
    }
}

impl WalkOptions {
    /// Checks the values.
    ///
    /// # Errors
    /// [`ReflexError::Invalid`] naming the bad option.
    pub fn validate(&self) -> Result<(), ReflexError> {
        let positive = |name: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(ReflexError::invalid(name, format!("{v} must be positive")))
            }
        };
        positive("duration_s", self.duration_s)?;
        positive("grf_limit_bw", self.grf_limit_bw)?;
        if !(self.settle_s >= 0.0 && self.settle_s.is_finite()) {
            return Err(ReflexError::invalid(
                "settle_s",
                format!("{} must be ≥ 0", self.settle_s),
            ));
        }
        if !(self.fall_com_fraction > 0.0 && self.fall_com_fraction < 1.0) {
            return Err(ReflexError::invalid(
                "fall_com_fraction",
                format!("{} must be in (0, 1)", self.fall_com_fraction),
            ));
        }
        if !self.non_foot_margin_m.is_finite() {
            return Err(ReflexError::invalid("non_foot_margin_m", "must be finite"));
        }
        for (k, p) in self.pushes.iter().enumerate() {
            if !(p.t_s >= 0.0 && p.t_s.is_finite() && p.impulse_ns.is_finite()) {
                return Err(ReflexError::invalid(
                    format!("pushes[{k}]"),
                    format!("{p:?}: time ≥ 0 and a finite impulse"),
                ));
            }
        }
        if let Some(r) = self.record {
            if r.every == 0 {
                return Err(ReflexError::invalid("record.every", "must be ≥ 1"));
            }
        }
        Ok(())
    }
}

/// Why a walk ended early.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fall {
    /// When, s.
    pub t_s: f64,
    /// What happened (centre of mass too low, a site on the ground, the simulation failed).
    pub cause: String,
}

/// A foot's loading after a swing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HeelStrike {
    /// Time, s.
    pub t_s: f64,
    /// 0 right, 1 left.
    pub leg: usize,
    /// The foot's heel, forward position, m.
    pub heel_x_m: f64,
}

/// A point of the run: time, centre of mass and whole-body energy so far.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Mark {
    /// Time, s.
    pub t_s: f64,
    /// Whole-body centre of mass, forward, m.
    pub com_x_m: f64,
    /// Whole-body metabolic energy from the start, J.
    pub energy_j: f64,
}

/// The average of a window of the walk between two [`Mark`]s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Window {
    /// Duration, s.
    pub duration_s: f64,
    /// Centre-of-mass travel, m.
    pub distance_m: f64,
    /// Mean speed, m/s.
    pub speed_m_per_s: f64,
    /// Whole-body metabolic rate, W/kg of body mass.
    pub metabolic_rate_w_per_kg: f64,
    /// Gross cost of transport, J/(kg·m) (+∞ without forward travel).
    pub cost_of_transport_j_per_kg_m: f64,
}

impl Window {
    /// The window from `a` to `b` for a body of `mass_kg` (`None` if it has no duration).
    pub fn between(a: &Mark, b: &Mark, mass_kg: f64) -> Option<Window> {
        let duration_s = b.t_s - a.t_s;
        if duration_s <= 0.0 {
            return None;
        }
        let distance_m = b.com_x_m - a.com_x_m;
        let energy = b.energy_j - a.energy_j;
        Some(Window {
            duration_s,
            distance_m,
            speed_m_per_s: distance_m / duration_s,
            metabolic_rate_w_per_kg: energy / (mass_kg * duration_s),
            cost_of_transport_j_per_kg_m: if distance_m > 0.0 {
                energy / (mass_kg * distance_m)
            } else {
                f64::INFINITY
            },
        })
    }
}

/// What a closed-loop walk did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkOutcome {
    /// Time asked for, s.
    pub requested_s: f64,
    /// Time simulated, s (less than asked after a fall).
    pub duration_s: f64,
    /// The fall that ended the run, if any.
    pub fell: Option<Fall>,
    /// Heel strikes in time order.
    pub heel_strikes: Vec<HeelStrike>,
    /// Marks at the start, at each heel strike, at the settling time (if reached) and at
    /// the end, in time order.
    pub marks: Vec<Mark>,
    /// The settling time of the options, s.
    pub settle_s: f64,
    /// Body mass, kg.
    pub body_mass_kg: f64,
    /// Time integral of the vertical GRF (both feet) above the limit, BW·s.
    pub grf_excess_bw_s: f64,
    /// Largest vertical GRF of one foot, BW.
    pub peak_foot_grf_bw: f64,
    /// Time integral of the magnitude of the joints' soft-limit moments (gait2dc limits,
    /// without the Riener & Edrich part), N·m·s.
    pub joint_limit_nm_s: f64,
    /// Time in each leg state, s: `[leg][GaitPhase::ALL index]`.
    pub phase_time_s: [[f64; 5]; 2],
    /// Initial state.
    pub initial_state: GaitState,
    /// Final state.
    pub final_state: GaitState,
    /// Recorded trajectory, if asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<Trajectory>,
}

impl WalkOutcome {
    /// The mark at the first heel strike after the `n`-th (1-based: `n = 2` is the second
    /// strike), or `None`.
    pub fn strike_mark(&self, n: usize) -> Option<&Mark> {
        let t = self.heel_strikes.get(n.checked_sub(1)?)?.t_s;
        self.marks.iter().find(|m| m.t_s == t)
    }

    /// The last mark (the end of the run).
    pub fn end(&self) -> &Mark {
        self.marks.last().expect("a walk has a start mark")
    }

    /// The window from the mark at `t_s` (the first at or after it) to the end.
    pub fn window_from(&self, t_s: f64) -> Option<Window> {
        let a = self.marks.iter().find(|m| m.t_s >= t_s - 1e-9)?;
        Window::between(a, self.end(), self.body_mass_kg)
    }

    /// The window after the settling time ([`WalkOptions::settle_s`]) to the end.
    pub fn settled(&self) -> Option<Window> {
        self.window_from(self.settle_s)
    }

    /// Step times after `from_s`, s: intervals between successive heel strikes that both
    /// lie after it, each with the leg that ends it.
    pub fn step_times(&self, from_s: f64) -> Vec<(usize, f64)> {
        self.heel_strikes
            .windows(2)
            .filter(|w| w[0].t_s >= from_s)
            .map(|w| (w[1].leg, w[1].t_s - w[0].t_s))
            .collect()
    }
}

/// The initial state of a controller's run on `model`: its pose, and muscles at the
/// isometric equilibrium with the STIMs the controller asks for in that pose (two
/// passes: first with the pre-stimulation, then with the controller's answer to the
/// forces that gives), so the stance leg starts loaded rather than limp.
///
/// # Errors
/// [`ReflexError::Gait`] if the pose is one the model cannot take.
pub fn initial_state<P: PhysicsModel>(
    model: &GaitModel<P>,
    c: &ReflexController,
) -> Result<GaitState, ReflexError> {
    let q = c.initial.qpos;
    let stim0 = [c.pre_stim; N_MUSCLES];
    let (act, lce) = metab_gait::initial::initial_muscles(model, &q, &stim0)?;
    let mut state = GaitState {
        time: 0.0,
        qpos: q,
        qvel: c.initial.qvel,
        act,
        lce,
    };
    let sim = GaitSim::new(model, &state)?;
    let mut runtime = ReflexRuntime::new(c, model.timestep());
    let stim = runtime.step(&BodySensors::of(&sim, true));
    let (act, lce) = metab_gait::initial::initial_muscles(model, &q, &stim)?;
    state.act = act;
    state.lce = lce;
    Ok(state)
}

/// Follows the feet: heel strikes, GRF excess and peaks.
struct Feet {
    weight_n: f64,
    limit_n: f64,
    /// Time each foot has been unloaded, s.
    unloaded_s: [f64; 2],
    loaded: [bool; 2],
    excess_n_s: f64,
    peak_n: f64,
}

impl Feet {
    /// One step of `h` ending at `t`: returns the legs that struck.
    fn observe(&mut self, h: f64, force: &[[f64; 2]; 4]) -> [bool; 2] {
        let foot = [force[0][1] + force[1][1], force[2][1] + force[3][1]];
        let total = foot[0] + foot[1];
        if total > self.limit_n {
            self.excess_n_s += (total - self.limit_n) * h;
        }
        let mut strike = [false; 2];
        for leg in 0..2 {
            self.peak_n = self.peak_n.max(foot[leg]);
            let now = foot[leg] >= LOADED_FOOT_BW * self.weight_n;
            if now && !self.loaded[leg] && self.unloaded_s[leg] >= MIN_SWING_S {
                strike[leg] = true;
            }
            if now {
                self.unloaded_s[leg] = 0.0;
            } else {
                self.unloaded_s[leg] += h;
            }
            self.loaded[leg] = now;
        }
        strike
    }
}

/// The generalised forces of a horizontal force `fx` (N) on the trunk's centre of mass.
fn trunk_push<P: PhysicsModel>(sim: &GaitSim<'_, P>, fx: f64) -> [f64; NQ] {
    let fr = sim.body_frames();
    let (jx, _) = point_jacobian(&fr, 0, fr.com[0]);
    jx.map(|j| j * fx)
}

/// Walks `c` on `model` (see the module docs).
///
/// # Errors
/// [`ReflexError::Invalid`] for bad options, [`ReflexError::Gait`] if the initial state is
/// one the model cannot take. A simulation that fails later is a [`Fall`].
pub fn walk<P: PhysicsModel>(
    model: &GaitModel<P>,
    c: &ReflexController,
    opts: &WalkOptions,
) -> Result<WalkOutcome, ReflexError> {
    opts.validate()?;
    c.validate()?;
    let init = initial_state(model, c)?;
    let mut sim = GaitSim::new(model, &init)?;
    let h = model.timestep();
    let n_steps = (opts.duration_s / h).round().max(1.0) as usize;
    let mass = model.body_mass_kg();
    let weight_n = mass * GRAVITY;
    let mut runtime = ReflexRuntime::new(c, h);
    let com0 = sim.com();
    let fall_z = opts.fall_com_fraction * com0[1];
    let mut marks = vec![Mark {
        t_s: 0.0,
        com_x_m: com0[0],
        energy_j: 0.0,
    }];
    let mut strikes = Vec::new();
    let mut feet = Feet {
        weight_n,
        limit_n: opts.grf_limit_bw * weight_n,
        unloaded_s: [0.0; 2],
        loaded: [false; 2],
        excess_n_s: 0.0,
        peak_n: 0.0,
    };
    // the feet that start loaded are in stance already: their loading is no strike
    let s0 = BodySensors::of(&sim, true);
    for leg in 0..2 {
        feet.loaded[leg] = s0.load_bw[leg] > 0.0;
        feet.unloaded_s[leg] = if feet.loaded[leg] { 0.0 } else { MIN_SWING_S };
    }
    let limits = &model.options().passive;
    let mut joint_limit = 0.0;
    let mut phase_time = [[0.0; 5]; 2];
    let mut traj = opts.record.map(|_| Trajectory::default());
    let every = opts.record.map_or(1, |r| r.every);
    let mut settled_marked = opts.settle_s <= 0.0;
    let mut fell = None;
    for n in 0..n_steps {
        let t = n as f64 * h;
        let sensors = BodySensors::of(&sim, n == 0);
        let stim = runtime.step(&sensors);
        let phases = runtime.phases();
        for leg in 0..2 {
            let k = GaitPhase::ALL
                .iter()
                .position(|p| *p == phases[leg])
                .unwrap_or(0);
            phase_time[leg][k] += h;
        }
        let fx: f64 = opts.pushes.iter().map(|p| p.force_at(t)).sum();
        let extra = if fx != 0.0 {
            trunk_push(&sim, fx)
        } else {
            [0.0; NQ]
        };
        let before = match (&traj, n % every == 0) {
            (Some(_), true) => Some(sim.state()),
            _ => None,
        };
        if let Err(e) = sim.step_with_torques(&stim, &extra) {
            fell = Some(Fall {
                t_s: t,
                cause: format!("the simulation failed: {e}"),
            });
            break;
        }
        let rep = *sim.last_step();
        if let (Some(tr), Some(s)) = (traj.as_mut(), before) {
            tr.push_basic(&s, &rep);
        }
        let q = sim.body().qpos();
        for leg in [metab_gait::names::Q_RIGHT, metab_gait::names::Q_LEFT] {
            for k in 0..3 {
                joint_limit += limits.joint(k).moment(q[leg + k], 0.0).abs() * h;
            }
        }
        let t1 = sim.time();
        let struck = feet.observe(h, &rep.contact_force_n);
        let need_mark = struck[0] || struck[1] || (!settled_marked && t1 >= opts.settle_s);
        if need_mark {
            let com = sim.com();
            let energy_j = sim.ledger().whole_body_j();
            for leg in 0..2 {
                if struck[leg] {
                    strikes.push(HeelStrike {
                        t_s: t1,
                        leg,
                        heel_x_m: sim.body().site(2 * leg)[0],
                    });
                }
            }
            settled_marked |= t1 >= opts.settle_s;
            marks.push(Mark {
                t_s: t1,
                com_x_m: com[0],
                energy_j,
            });
        }
        // sites and centre of mass are those at the start of this step (one step's lag)
        let com_z = sim.com()[1];
        let touch = (FIRST_NON_FOOT_SITE..SITES.len())
            .find(|&s| sim.body().site(s)[1] < opts.non_foot_margin_m);
        if com_z < fall_z || !com_z.is_finite() {
            fell = Some(Fall {
                t_s: t1,
                cause: format!(
                    "the centre of mass fell to {com_z:.3} m, below {} of its start height {:.3} m",
                    opts.fall_com_fraction, com0[1]
                ),
            });
        } else if let Some(s) = touch {
            fell = Some(Fall {
                t_s: t1,
                cause: format!("the {} touched the ground", SITES[s]),
            });
        }
        if fell.is_some() {
            break;
        }
    }
    if sim.sync_kinematics().is_ok() {
        let com = sim.com();
        let t = sim.time();
        if marks.last().is_some_and(|m| m.t_s < t) {
            marks.push(Mark {
                t_s: t,
                com_x_m: com[0],
                energy_j: sim.ledger().whole_body_j(),
            });
        }
    }
    Ok(WalkOutcome {
        requested_s: n_steps as f64 * h,
        duration_s: sim.time(),
        fell,
        heel_strikes: strikes,
        marks,
        settle_s: opts.settle_s,
        body_mass_kg: mass,
        grf_excess_bw_s: feet.excess_n_s / weight_n,
        peak_foot_grf_bw: feet.peak_n / weight_n,
        joint_limit_nm_s: joint_limit,
        phase_time_s: phase_time,
        initial_state: init,
        final_state: sim.state(),
        trajectory: traj,
    })
}

/// The gait model a controller names: its `model` (a file of the repository's `models/`;
/// `models/gait2d.xml` when absent) with its `muscles` (a named set; the shipped set when
/// absent), at the model file's timestep.
///
/// # Errors
/// [`ReflexError::Invalid`] for an unknown muscle set, [`ReflexError::Gait`] if the model
/// does not load.
pub fn model_for(c: &ReflexController) -> Result<GaitModel, ReflexError> {
    use metab_gait::muscle_sets::MuscleSetName;
    let set = match c.muscles.as_deref() {
        None => MuscleSetName::Shipped,
        Some(name) => MuscleSetName::from_name(name).ok_or_else(|| {
            ReflexError::invalid(
                "muscles",
                format!("{name:?} is not a named muscle set (shipped, calibrated)"),
            )
        })?,
    }
    .load()?;
    let mjcf = metab_gait::body_models::step_body(c.model.as_deref())?;
    Ok(GaitModel::load_matching_contact(
        mjcf,
        &set,
        metab_gait::GaitOptions::default(),
        None,
    )?)
}
