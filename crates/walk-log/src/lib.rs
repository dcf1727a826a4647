//! # metab-walk-log
//!
//! The run log of a walking simulation: what `metab walk simulate` (and the walking rows of
//! `metab reproduce`, the best steps of `metab walk optimise` and `metab walk sweep`)
//! write, and what `metab replay` needs to re-create it bit for bit. A library user writes
//! the same file with [`simulate_and_log`]; the CLI only parses options and prints.
//!
//! # What is logged
//! * Metadata `metab.run` ([`RunMetadata`]): the command line; `config` = [`WalkConfig`]
//!   (the exact [`StepParams`] and [`SimOptions`], the model file's absolute path, the
//!   time step, the muscle file and its SHA-256, body mass); `model_sha256` of the MJCF
//!   bytes; `params` = the step parameters as one vector ([`PARAMS_LAYOUT`]); no seed (the
//!   simulation is deterministic); crate version; the git commit the binary was built from.
//! * State channels, every `state_every`-th step ([`Sampling`]; `walk simulate --log-every`,
//!   default 1 = every step): record `k` is step `n = k·state_every`, with the state at its
//!   start (time, qpos, qvel, ACT, LCE, centre of mass, energy so far) and what happened
//!   over it (STIM, VCE, force, the UMB03 rate terms, ground forces):
//!   `/joint_state` (the 9 coordinates of [`JOINTS`]), `/muscles` (16 muscles: STIM, ACT,
//!   LCE, VCE, force, activation/maintenance/shortening-lengthening heat, CE work rate,
//!   total in W/kg of muscle and W), `/energy` (whole-body rate W/kg of body mass, energy
//!   since the start J and J/kg, centre-of-mass travel m), `/grf` (heel + toe force per
//!   foot, N).
//! * The 3D view, every `viz_every`-th step (default 5, i.e. 10 ms at the 2 ms step):
//!   `/tf` (`foxglove.FrameTransforms`: each of the seven segments in `world`, legs drawn
//!   at y = ∓0.09 m as in the MJCF) and `/scene` (`foxglove.SceneUpdate`: segments as grey
//!   lines, muscles as lines coloured by ACT, blue 0 → red 1).
//!
//! The muscle lines are schematic: the model has constant moment arms, not muscle paths,
//! so each muscle is drawn through one point per joint it crosses, offset from the joint
//! centre by its moment arm (anterior for a positive arm at hip and knee, as the signs of
//! `models/gait2d.xml` say), from 12 cm up its first segment to 12 cm down its last one
//! (ankle muscles end at the heel when they plantarflex, mid-foot when they dorsiflex).
//!
//! ```
//! use metab_gait::{SimOptions, StepParams};
//! use metab_walk_log::{simulate_and_log, ModelSource};
//!
//! // One step of the example excitations on the default model, logged and read back.
//! let step = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/walk-example.json");
//! let source = ModelSource::shipped();
//! let model = source.load()?;
//! let params = StepParams::from_path(step)?;
//! let path = std::env::temp_dir().join(format!("walk-log-doc-{}.mcap", std::process::id()));
//! let (outcome, written) = simulate_and_log(&path, &source, &model, &params,
//!     &SimOptions::default(), Some(step.as_ref()), None)?;
//! let log = metab_runlog::RunLog::open(&written.path)?;
//! assert!(log.recovery.complete && outcome.duration_s > 0.0);
//! std::fs::remove_file(&path)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::path::{Path, PathBuf};

use metab_gait::names::{muscle_names, BODIES, JOINTS, NQ, N_MUSCLES, Q_LEFT, Q_RIGHT};
use metab_gait::params::RecordOptions;
use metab_gait::physics::{PhysicsModel, SITES};
use metab_gait::planar::{CHAINS, NB};
use metab_gait::{simulate, GaitModel, GaitOptions, Outcome, SimOptions, StepParams};
use metab_muscle::MuscleSet;
use metab_runlog::foxglove::{
    body_scene, FrameTransform, FrameTransforms, MuscleLine, SceneUpdate, SegmentLine,
};
use metab_runlog::{
    EnergyState, GroundReaction, JointState, MuscleState, RunLog, RunLogError, RunLogWriter,
    RunMetadata, Sampling, WriteSummary,
};
use serde::{Deserialize, Serialize};

mod error;
pub mod optimiser;
pub use error::WalkLogError;

/// Results of this crate.
pub type Result<T, E = WalkLogError> = std::result::Result<T, E>;

/// `config.kind` of a walking-simulation log.
pub const KIND: &str = "walk simulate";
/// Version of [`WalkConfig`]'s layout.
pub const CONFIG_VERSION: u32 = 1;
/// What `RunMetadata::params` holds for a walking simulation.
pub const PARAMS_LAYOUT: &str = "step_duration_s, stim_floor, initial.speed_m_per_s, then \
     for each muscle in model order (right iliopsoas .. tibialis_anterior, then left): \
     t0, t1, t2, t3 (s), a1, a2, a3";
/// Default `--viz-every`: the 3D view every 5th step (10 ms at the 2 ms time step).
pub const DEFAULT_VIZ_EVERY: u32 = 5;
/// Lateral position of the right and left legs in the 3D view, m (picture only, as the
/// MJCF offsets them; the model is planar).
const LEG_Y: [f64; 2] = [-0.09, 0.09];

/// The `config` of a walking-simulation log: everything needed to re-run it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkConfig {
    /// [`KIND`].
    pub kind: String,
    /// [`CONFIG_VERSION`].
    pub config_version: u32,
    /// The step-parameter file as the user named it (`None` for shipped parameters read by
    /// `metab reproduce`, which gives its path here too).
    pub excitations: Option<String>,
    /// The step parameters, exactly.
    pub step_params: StepParams,
    /// The simulation options, exactly (with the recording the log used).
    pub sim_options: SimOptions,
    /// The MJCF, absolute path.
    pub model_path: String,
    /// Time step used, s.
    pub timestep_s: f64,
    /// Whether `timestep_s` replaced the MJCF's (`--timestep`).
    pub timestep_override: bool,
    /// The muscle file, absolute path (`None`: the shipped `models/muscles.json`, built in).
    pub muscles_path: Option<String>,
    /// SHA-256 of the muscle file's bytes (of the built-in text when shipped).
    pub muscles_sha256: String,
    /// Body mass of the model, kg.
    pub body_mass_kg: f64,
    /// [`PARAMS_LAYOUT`].
    pub params_layout: String,
}

/// Where the model of a walking simulation comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSource {
    /// The MJCF.
    pub model_path: PathBuf,
    /// The muscle file (`None` = shipped).
    pub muscles_path: Option<PathBuf>,
    /// Time step replacing the MJCF's.
    pub timestep_s: Option<f64>,
}

impl ModelSource {
    /// The default model (`models/gait2d.xml`, shipped muscles).
    pub fn shipped() -> Self {
        ModelSource {
            model_path: metab_gait::default_model_path(),
            muscles_path: None,
            timestep_s: None,
        }
    }

    /// Loads the model.
    ///
    /// # Errors
    /// Unreadable or invalid files.
    pub fn load(&self) -> Result<GaitModel> {
        let muscles = match &self.muscles_path {
            Some(p) => MuscleSet::from_path(p).map_err(|source| WalkLogError::Muscles {
                path: p.clone(),
                source,
            })?,
            None => GaitModel::shipped_muscles()?,
        };
        let model = GaitModel::load_matching_contact(
            &self.model_path,
            &muscles,
            GaitOptions::default(),
            self.timestep_s,
        )
        .map_err(|source| WalkLogError::Model {
            path: self.model_path.clone(),
            source,
        })?;
        Ok(model)
    }

    /// SHA-256 of the MJCF (with every file it includes, each as its length and bytes, when
    /// it includes any) and of the muscle file (the built-in text when shipped).
    ///
    /// # Errors
    /// Unreadable files.
    pub fn hashes(&self) -> Result<(String, String)> {
        // a model without includes keeps the hash of its bytes (as older logs have it);
        // with includes, every file it loads counts (issue #26, item 5)
        let files = metab_gait::mj::mjcf_files(&self.model_path);
        let model = if files.len() <= 1 {
            metab_runlog::sha256_file(&self.model_path)?
        } else {
            let mut all = Vec::new();
            for f in &files {
                let bytes = std::fs::read(f).map_err(|source| RunLogError::Io {
                    action: "cannot read",
                    path: f.clone(),
                    source,
                })?;
                all.extend_from_slice(format!("{}\n", bytes.len()).as_bytes());
                all.extend_from_slice(&bytes);
            }
            metab_runlog::sha256_hex(&all)
        };
        let muscles = match &self.muscles_path {
            Some(p) => metab_runlog::sha256_file(p)?,
            None => metab_runlog::sha256_hex(metab_muscle::presets::UMB03_EIGHT_JSON.as_bytes()),
        };
        Ok((model, muscles))
    }
}

/// A [`Sampling`] with the checks of the CLI's `--log-every` / `--viz-every`.
///
/// # Errors
/// [`WalkLogError::Sampling`]: zero, or a `viz_every` that is not a multiple of `every`.
pub fn sampling(timestep_s: f64, every: u32, viz_every: Option<u32>) -> Result<Sampling> {
    if every == 0 {
        return Err(WalkLogError::Sampling(
            "--log-every must be at least 1".into(),
        ));
    }
    let viz = viz_every.unwrap_or_else(|| every * DEFAULT_VIZ_EVERY.div_ceil(every));
    if viz == 0 || !viz.is_multiple_of(every) {
        return Err(WalkLogError::Sampling(format!(
            "--viz-every ({viz}) must be a positive multiple of --log-every ({every})"
        )));
    }
    Ok(Sampling {
        timestep_s,
        state_every: every,
        viz_every: viz,
    })
}

/// The simulation options with the recording a log needs.
pub fn recording(opts: &SimOptions, sampling: &Sampling) -> SimOptions {
    SimOptions {
        record: Some(RecordOptions {
            every: sampling.state_every as usize,
            detail: true,
        }),
        ..*opts
    }
}

/// The step parameters as one vector ([`PARAMS_LAYOUT`]).
pub fn params_vector(p: &StepParams) -> Result<Vec<f64>> {
    let mut v = vec![p.step_duration_s, p.stim_floor, p.initial.speed_m_per_s];
    for e in p.patterns()? {
        v.extend(e.times_s);
        v.extend(e.amplitudes);
    }
    Ok(v)
}

/// What a walking-simulation log is about.
pub struct LogInputs<'a> {
    /// The model.
    pub model: &'a GaitModel,
    /// Where it came from.
    pub source: &'a ModelSource,
    /// The step parameters.
    pub params: &'a StepParams,
    /// The options, with the log's recording ([`recording`]).
    pub opts: &'a SimOptions,
    /// The step-parameter file, as named.
    pub excitations: Option<&'a Path>,
    /// Sampling.
    pub sampling: Sampling,
    /// The git commit of the program writing the log, if known (the `metab` CLI records
    /// the commit it was built from).
    pub git_commit: Option<String>,
}

/// The run metadata of a walking simulation.
///
/// # Errors
/// Unreadable model or muscle files.
pub fn metadata(i: &LogInputs<'_>) -> Result<RunMetadata> {
    let (model_sha, muscles_sha) = i.source.hashes()?;
    let abs = |p: &Path| {
        std::fs::canonicalize(p)
            .unwrap_or_else(|_| p.to_owned())
            .display()
            .to_string()
    };
    let config = WalkConfig {
        kind: KIND.into(),
        config_version: CONFIG_VERSION,
        excitations: i.excitations.map(|p| p.display().to_string()),
        step_params: i.params.clone(),
        sim_options: *i.opts,
        model_path: abs(&i.source.model_path),
        timestep_s: i.model.timestep(),
        timestep_override: i.source.timestep_s.is_some(),
        muscles_path: i.source.muscles_path.as_deref().map(abs),
        muscles_sha256: muscles_sha,
        body_mass_kg: i.model.body_mass_kg(),
        params_layout: PARAMS_LAYOUT.into(),
    };
    Ok(RunMetadata {
        command_line: std::env::args_os()
            .map(|a| a.to_string_lossy().into_owned())
            .collect(),
        config: serde_json::to_value(&config)?,
        model_name: i.source.model_path.display().to_string(),
        model_sha256: model_sha,
        params: params_vector(i.params)?,
        seed: None,
        crate_version: env!("CARGO_PKG_VERSION").into(),
        git_commit: i.git_commit.clone(),
        sampling: i.sampling,
    })
}

/// The walking configuration of a log.
///
/// # Errors
/// A log of something else (an optimiser run, another version).
pub fn walk_config(log: &RunLog) -> Result<WalkConfig> {
    let kind = log.metadata.config.get("kind").and_then(|k| k.as_str());
    if kind != Some(KIND) {
        return Err(WalkLogError::NotWalking(format!(
            "{} is not the log of a walking simulation (its config kind is {}); only logs of \
             `metab walk simulate` and `metab reproduce` can be replayed",
            log.path.display(),
            kind.map_or("missing".to_owned(), |k| format!("{k:?}"))
        )));
    }
    let c: WalkConfig = serde_json::from_value(log.metadata.config.clone()).map_err(|e| {
        WalkLogError::NotWalking(format!(
            "{}: unreadable walking configuration: {e}",
            log.path.display()
        ))
    })?;
    if c.config_version != CONFIG_VERSION {
        return Err(WalkLogError::NotWalking(format!(
            "{}: walking configuration version {} (this metab reads {CONFIG_VERSION})",
            log.path.display(),
            c.config_version
        )));
    }
    Ok(c)
}

/// Every record of a walking-simulation log, by channel.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Records {
    /// `/joint_state`.
    pub joint_states: Vec<JointState>,
    /// `/muscles`.
    pub muscles: Vec<MuscleState>,
    /// `/energy`.
    pub energy: Vec<EnergyState>,
    /// `/grf`.
    pub grf: Vec<GroundReaction>,
    /// `/tf`.
    pub transforms: Vec<FrameTransforms>,
    /// `/scene`.
    pub scenes: Vec<SceneUpdate>,
}

impl Records {
    /// The records of a log that was read back.
    pub fn of_log(log: &RunLog) -> Self {
        Records {
            joint_states: log.joint_states.clone(),
            muscles: log.muscles.clone(),
            energy: log.energy.clone(),
            grf: log.grf.clone(),
            transforms: log.transforms.clone(),
            scenes: log.scenes.clone(),
        }
    }

    /// The records of a simulation recorded with [`recording`]`(_, sampling)`.
    ///
    /// # Errors
    /// An outcome without the detailed trajectory.
    pub fn of_outcome(model: &GaitModel, outcome: &Outcome, sampling: &Sampling) -> Result<Self> {
        let tr = outcome
            .trajectory
            .as_ref()
            .ok_or(WalkLogError::NoTrajectory(
                "the simulation recorded no trajectory",
            ))?;
        let n = tr.time.len();
        if tr.energy_rates.len() != n || tr.sites.len() != n || tr.body_origin.len() != n {
            return Err(WalkLogError::NoTrajectory(
                "the simulation recorded no detail (RecordOptions::detail)",
            ));
        }
        let mass = model.body_mass_kg();
        let joints: Vec<String> = JOINTS.iter().map(|s| s.to_string()).collect();
        let muscles = muscle_names();
        let stride = viz_stride(sampling);
        let coef = model.physics().tendon_coef();
        let mut r = Records::default();
        for k in 0..n {
            let t = tr.time[k];
            r.joint_states.push(JointState {
                t,
                names: joints.clone(),
                qpos: tr.qpos[k].to_vec(),
                qvel: tr.qvel[k].to_vec(),
            });
            let rates = &tr.energy_rates[k];
            let pick = |f: fn(&metab_energy::EnergyRates) -> f64| rates.iter().map(f).collect();
            r.muscles.push(MuscleState {
                t,
                names: muscles.clone(),
                stim: tr.stim[k].to_vec(),
                act: tr.act[k].to_vec(),
                lce: tr.lce[k].to_vec(),
                vce: tr.vce[k].to_vec(),
                force: tr.force_n[k].to_vec(),
                activation_heat: pick(|r| r.activation_heat),
                maintenance_heat: pick(|r| r.maintenance_heat),
                sl_heat: pick(|r| r.sl_heat),
                work_rate: pick(|r| r.work_rate),
                total: pick(|r| r.total),
                total_w: tr.muscle_rate_w[k].to_vec(),
            });
            let e = tr.cumulative_energy_j[k];
            r.energy.push(EnergyState {
                t,
                rate_w_per_kg: tr.whole_body_rate_w[k] / mass,
                cumulative_j_per_kg: e / mass,
                cumulative_j: e,
                distance_m: tr.com[k][0] - tr.com[0][0],
            });
            let f = &tr.contact_force_n[k];
            r.grf.push(GroundReaction {
                t,
                right: [f[0][0] + f[1][0], f[0][1] + f[1][1]],
                left: [f[2][0] + f[3][0], f[2][1] + f[3][1]],
            });
            if k % stride == 0 {
                let pose = Pose {
                    qpos: &tr.qpos[k],
                    origin: &tr.body_origin[k],
                    sites: &tr.sites[k],
                };
                r.transforms.push(pose.transforms(t));
                r.scenes.push(pose.scene(t, coef, &tr.act[k]));
            }
        }
        Ok(r)
    }

    /// Writes every record of [`Records::of_outcome`]`(_, _, sampling)`, in time order
    /// across channels.
    ///
    /// # Errors
    /// A record the writer refuses.
    pub fn write(&self, w: &mut RunLogWriter, sampling: &Sampling) -> Result<()> {
        let stride = viz_stride(sampling);
        for k in 0..self.joint_states.len() {
            w.write(&self.joint_states[k])?;
            w.write(&self.muscles[k])?;
            w.write(&self.energy[k])?;
            w.write(&self.grf[k])?;
            if k % stride == 0 {
                w.write(&self.transforms[k / stride])?;
                w.write(&self.scenes[k / stride])?;
            }
        }
        Ok(())
    }
}

/// Every how many state records the 3D view is logged.
fn viz_stride(s: &Sampling) -> usize {
    (s.viz_every / s.state_every.max(1)).max(1) as usize
}

/// The body at one instant, from the detailed trajectory.
struct Pose<'a> {
    qpos: &'a [f64; NQ],
    origin: &'a [[f64; 2]; NB],
    sites: &'a [[f64; 2]; SITES.len()],
}

/// Index of a site in [`SITES`].
fn site(name: &str) -> usize {
    SITES
        .iter()
        .position(|s| *s == name)
        .expect("a site of the gait model")
}

impl Pose<'_> {
    /// World position of a body-plane point `p` on side `side` (0 right, 1 left, `None` for
    /// the trunk).
    fn world(p: [f64; 2], side: Option<usize>) -> [f64; 3] {
        [p[0], side.map_or(0.0, |s| LEG_Y[s]), p[1]]
    }

    /// Side of body `b` (0 right, 1 left), `None` for the trunk.
    fn side_of_body(b: usize) -> Option<usize> {
        match b {
            0 => None,
            1..=3 => Some(0),
            _ => Some(1),
        }
    }

    /// `/tf`: each segment's pose in `world`. The segment angle is the sum of the hinge
    /// angles down its chain; every hinge turns about −y.
    fn transforms(&self, t: f64) -> FrameTransforms {
        let transforms = (0..NB)
            .map(|b| {
                let phi: f64 = CHAINS[b]
                    .iter()
                    .filter(|&&j| j >= 2)
                    .map(|&j| self.qpos[j])
                    .sum();
                let (s, c) = (0.5 * phi).sin_cos();
                FrameTransform::from_mujoco(
                    t,
                    BODIES[b],
                    "world",
                    Self::world(self.origin[b], Self::side_of_body(b)),
                    [c, 0.0, -s, 0.0],
                )
            })
            .collect();
        FrameTransforms { transforms }
    }

    /// `/scene`: segments and schematic muscle lines coloured by `act`.
    fn scene(&self, t: f64, coef: &[[f64; NQ]; N_MUSCLES], act: &[f64; N_MUSCLES]) -> SceneUpdate {
        let mut names: Vec<String> = vec!["trunk".into()];
        let mut ends = vec![(
            Self::world(self.sites[site("hip")], None),
            Self::world(self.sites[site("head")], None),
        )];
        for (side, sfx) in ["r", "l"].iter().enumerate() {
            let b0 = 1 + 3 * side;
            let o = |b: usize| Self::world(self.origin[b], Some(side));
            let s = |n: &str| Self::world(self.sites[site(&format!("{n}_{sfx}"))], Some(side));
            for (name, a, b) in [
                ("thigh", o(b0), o(b0 + 1)),
                ("shank", o(b0 + 1), o(b0 + 2)),
                ("foot", o(b0 + 2), s("toe")),
                ("sole", s("heel"), s("toe")),
            ] {
                names.push(format!("{name}_{sfx}"));
                ends.push((a, b));
            }
        }
        let segments: Vec<SegmentLine<'_>> = names
            .iter()
            .zip(&ends)
            .map(|(n, &(from, to))| SegmentLine { name: n, from, to })
            .collect();
        let muscle_names = muscle_names();
        let paths: Vec<Vec<[f64; 3]>> = (0..N_MUSCLES).map(|i| self.muscle_path(i, coef)).collect();
        let muscles: Vec<MuscleLine<'_>> = (0..N_MUSCLES)
            .map(|i| MuscleLine {
                name: &muscle_names[i],
                points: &paths[i],
                act: act[i],
            })
            .collect();
        body_scene(t, "world", &segments, &muscles)
    }

    /// The schematic path of muscle `i` (see the module docs).
    fn muscle_path(&self, i: usize, coef: &[[f64; NQ]; N_MUSCLES]) -> Vec<[f64; 3]> {
        const ALONG: f64 = 0.12;
        let side = i / (N_MUSCLES / 2);
        let q0 = if side == 0 { Q_RIGHT } else { Q_LEFT };
        let b0 = 1 + 3 * side;
        let hip = self.origin[b0];
        let knee = self.origin[b0 + 1];
        let ankle = self.origin[b0 + 2];
        let unit = |a: [f64; 2], b: [f64; 2]| {
            let d = [b[0] - a[0], b[1] - a[1]];
            let n = d[0].hypot(d[1]).max(1e-9);
            [d[0] / n, d[1] / n]
        };
        let thigh = unit(hip, knee);
        let shank = unit(knee, ankle);
        // Joint centre and the leg's direction below it, per joint (hip, knee, ankle).
        let joints = [(hip, thigh), (knee, shank), (ankle, shank)];
        let mut via = Vec::new();
        let mut first = None;
        let mut last = None;
        for (k, &(c, u)) in joints.iter().enumerate() {
            let arm = -coef[i][q0 + k];
            if arm == 0.0 {
                continue;
            }
            // Rotating the leg direction a quarter turn counter-clockwise (in the x-z view)
            // points anterior: a positive moment arm lies in front at hip and knee, and
            // dorsiflexors in front at the ankle.
            let n = [-u[1], u[0]];
            via.push([c[0] + arm * n[0], c[1] + arm * n[1]]);
            first.get_or_insert((u, k));
            last = Some((u, k, arm));
        }
        let (Some((u0, _)), Some((u1, k1, arm1))) = (first, last) else {
            return Vec::new();
        };
        let mut pts = Vec::with_capacity(via.len() + 2);
        let v0 = via[0];
        pts.push([v0[0] - ALONG * u0[0], v0[1] - ALONG * u0[1]]);
        pts.extend(via.iter().copied());
        let v1 = *via.last().expect("at least one joint");
        let end = if k1 == 2 {
            let sfx = if side == 0 { "r" } else { "l" };
            if arm1 < 0.0 {
                self.sites[site(&format!("heel_{sfx}"))]
            } else {
                let toe = self.sites[site(&format!("toe_{sfx}"))];
                [0.5 * (ankle[0] + toe[0]), 0.5 * (ankle[1] + toe[1])]
            }
        } else {
            [v1[0] + ALONG * u1[0], v1[1] + ALONG * u1[1]]
        };
        pts.push(end);
        pts.into_iter()
            .map(|p| Self::world(p, Some(side)))
            .collect()
    }
}

/// A run log being written for a walking simulation.
pub struct WalkLog {
    writer: RunLogWriter,
    sampling: Sampling,
}

impl WalkLog {
    /// Starts the log at `path` (before simulating, so an unwritable folder fails first).
    ///
    /// # Errors
    /// Unwritable path, unreadable model files, a path that is one of the run's input files
    /// or a device ([`metab_runlog::OutputError`] inside [`WalkLogError::Start`]).
    pub fn create(path: &Path, inputs: &LogInputs<'_>) -> Result<Self> {
        // never write the log over one of the files the run reads (issue #26, item 1)
        let read: Vec<&Path> = [Some(inputs.source.model_path.as_path())]
            .into_iter()
            .chain([inputs.source.muscles_path.as_deref(), inputs.excitations])
            .flatten()
            .collect();
        metab_runlog::check_output(path, &read).map_err(|e| WalkLogError::Start {
            path: path.to_owned(),
            source: e.into(),
        })?;
        let meta = metadata(inputs)?;
        let writer = RunLogWriter::create(path, &meta).map_err(|source| WalkLogError::Start {
            path: path.to_owned(),
            source,
        })?;
        Ok(WalkLog {
            writer,
            sampling: inputs.sampling,
        })
    }

    /// Simulates and logs: runs `simulate` with the log's recording, writes the records and
    /// finishes the file. On a failed simulation the unfinished log is removed.
    ///
    /// # Errors
    /// The simulation's error, or a failure to write the log.
    pub fn simulate(
        mut self,
        model: &GaitModel,
        params: &StepParams,
        opts: &SimOptions,
    ) -> Result<(Outcome, WriteSummary)> {
        let opts = recording(opts, &self.sampling);
        let outcome = match simulate(model, params, &opts) {
            Ok(o) => o,
            Err(e) => {
                self.abandon();
                return Err(e.into());
            }
        };
        let records = Records::of_outcome(model, &outcome, &self.sampling)?;
        records.write(&mut self.writer, &self.sampling)?;
        let summary = self.writer.finish()?;
        Ok((outcome, summary))
    }

    /// Drops the unfinished log and its `.partial` file.
    pub fn abandon(self) {
        let partial = self.writer.partial_path().to_owned();
        drop(self.writer);
        let _ = std::fs::remove_file(partial);
    }
}

/// One line for a finished log.
pub fn describe(s: &WriteSummary) -> String {
    let n: u64 = s.messages.iter().map(|(_, n)| n).sum();
    format!(
        "run log {} ({n} messages, {:.1} kB; replay with `metab replay {}`)",
        s.path.display(),
        s.bytes as f64 / 1e3,
        s.path.display()
    )
}

/// The default log of `walk simulate --excitations FILE`: `FILE`'s name with `.mcap`, in
/// the current directory.
pub fn default_log_path(excitations: &Path) -> PathBuf {
    let stem = excitations
        .file_stem()
        .map_or_else(|| "walk".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from(format!("{stem}.mcap"))
}

/// Simulates `params` on `model` (loaded from `source`) and logs the run at `path`, every
/// step with the 3D view every [`DEFAULT_VIZ_EVERY`]th, as `metab walk simulate --log path`
/// does. For other commands that simulate a step (`metab reproduce`, the optimiser's best).
///
/// # Errors
/// An unwritable path, unreadable model files, the simulation's error.
pub fn simulate_and_log(
    path: &Path,
    source: &ModelSource,
    model: &GaitModel,
    params: &StepParams,
    opts: &SimOptions,
    excitations: Option<&Path>,
    git_commit: Option<String>,
) -> Result<(Outcome, WriteSummary)> {
    let sampling = sampling(model.timestep(), 1, None)?;
    let rec = recording(opts, &sampling);
    let inputs = LogInputs {
        model,
        source,
        params,
        opts: &rec,
        excitations,
        sampling,
        git_commit,
    };
    WalkLog::create(path, &inputs)?.simulate(model, params, opts)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run's model hash covers every file the MJCF includes (issue #26, item 5: a
    /// changed included body was accepted by `--resume`); a model without includes keeps
    /// the hash of its bytes.
    #[test]
    fn model_hashes_cover_included_files() {
        let dir = std::env::temp_dir().join(format!("walk-log-inc-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let text = std::fs::read_to_string(metab_gait::DEFAULT_MODEL_PATH).unwrap();
        let (start, end) = (text.find("<size ").unwrap(), text.find("<visual>").unwrap());
        let main = format!(
            "{}<include file=\"size.xml\"/>{}",
            &text[..start],
            &text[end..]
        );
        std::fs::write(dir.join("main.xml"), main).unwrap();
        std::fs::write(
            dir.join("size.xml"),
            format!("<mujoco>{}</mujoco>", &text[start..end]),
        )
        .unwrap();
        let source = |p: &Path| ModelSource {
            model_path: p.to_owned(),
            muscles_path: None,
            timestep_s: None,
        };
        let main = dir.join("main.xml");
        let before = source(&main).hashes().unwrap().0;
        std::fs::write(
            dir.join("size.xml"),
            format!("<mujoco>{} </mujoco>", &text[start..end]),
        )
        .unwrap();
        assert_ne!(before, source(&main).hashes().unwrap().0);
        let plain = Path::new(metab_gait::DEFAULT_MODEL_PATH);
        assert_eq!(
            source(plain).hashes().unwrap().0,
            metab_runlog::sha256_file(plain).unwrap()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn sampling_checks_its_options() {
        let s = sampling(0.002, 2, None).unwrap();
        assert_eq!((s.state_every, s.viz_every), (2, 6));
        assert_eq!(
            sampling(0.002, 1, None).unwrap().viz_every,
            DEFAULT_VIZ_EVERY
        );
        for (every, viz, msg) in [
            (0, None, "--log-every must be at least 1"),
            (2, Some(3), "must be a positive multiple"),
            (2, Some(0), "must be a positive multiple"),
        ] {
            let e = sampling(0.002, every, viz).unwrap_err();
            assert!(matches!(e, WalkLogError::Sampling(_)));
            assert!(e.to_string().contains(msg), "{e}");
        }
    }

    #[test]
    fn default_log_path_is_the_excitations_stem() {
        assert_eq!(
            default_log_path(Path::new("models/walk-1.2.json")),
            PathBuf::from("walk-1.2.mcap")
        );
    }
}
