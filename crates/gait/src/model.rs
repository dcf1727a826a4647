//! The immutable gait model: physics model, muscle parameters, passive joints, contact and
//! energy settings. Shared (`&GaitModel` is `Sync`) by any number of simulations.

use std::path::Path;

use metab_energy::{EnergyLanes, EnergyOptions, MuscleEnergy, WholeBody};
use metab_muscle::{ImplicitOptions, MuscleLanes, MuscleParams, MuscleSet};
use serde::{Deserialize, Serialize};

use crate::contact::ContactParams;
use crate::error::GaitError;
use crate::mj::MjPhysics;
use crate::names::{muscle_name, MUSCLE_GROUPS, NQ, N_MUSCLES};
use crate::passive::PassiveJoints;
use crate::paths::SparsePaths;
use crate::physics::PhysicsModel;

/// `models/gait2d.xml` where it is found at run time ([`crate::data::models_dir`]: an
/// installed or copied program has its own copy).
pub fn default_model_path() -> std::path::PathBuf {
    crate::data::model_file("gait2d.xml")
}

/// `models/gait2d-mjcontact.xml` where it is found at run time
/// ([`crate::data::models_dir`]).
pub fn mjcontact_model_path() -> std::path::PathBuf {
    crate::data::model_file("gait2d-mjcontact.xml")
}

/// `models/gait2d.xml` of the source tree this was built from (tests and benches; the
/// program uses [`default_model_path`]) (explicit contact law).
pub const DEFAULT_MODEL_PATH: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/gait2d.xml");
/// `models/gait2d-mjcontact.xml` of this repository (MuJoCo's own contacts).
pub const MJCONTACT_MODEL_PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../models/gait2d-mjcontact.xml"
);

/// Which ground contact the simulation applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContactKind {
    /// The explicit heel/toe law of Ackermann & van den Bogert (2010), applied from Rust
    /// (velocity-implicit, see [`crate::contact`]). Needs MuJoCo contacts off in the MJCF.
    #[default]
    Explicit,
    /// MuJoCo's own contacts (heel/toe sphere geoms in the MJCF); nothing is applied from
    /// Rust. For comparison (`models/gait2d-mjcontact.xml`).
    Mujoco,
}

/// Settings of the gait model that do not change between simulations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaitOptions {
    /// Ground contact.
    pub contact_kind: ContactKind,
    /// Constants of the explicit contact law.
    pub contact: ContactParams,
    /// Passive joint moments (soft limits; the Riener & Edrich joints of
    /// [`crate::passive::PassiveJoints::coupled`] are also turned on by the MJCF's
    /// `passive_riener_edrich_1999` numeric).
    pub passive: PassiveJoints,
    /// Energy model options. Default: aerobic, S = 1.5 (UMB03, walking).
    pub energy: EnergyOptions,
    /// Whole-body terms: body mass (set from the MJCF's masses when loading) and the
    /// 1.2 W/kg of non-muscle tissue.
    pub body: WholeBody,
    /// Settings of the implicit CE-length solve. Default: tolerance 1e-6 of LCEOPT on the
    /// last Newton correction (warm-started solves take about two residual evaluations at
    /// dt = 2 ms; on the shipped example over 0.9 s the metabolic energy and distance
    /// differ from a 1e-12 solve by 4e-9 and 2e-9 relative, the timestep error at 2 ms is
    /// 3e-3), at most 60 iterations.
    pub implicit: ImplicitOptions,
}

impl Default for GaitOptions {
    fn default() -> Self {
        GaitOptions {
            contact_kind: ContactKind::Explicit,
            contact: ContactParams::default(),
            passive: PassiveJoints::default(),
            energy: EnergyOptions::aerobic(),
            body: WholeBody::default(),
            implicit: ImplicitOptions {
                tol_lce_rel: 1e-6,
                ..ImplicitOptions::default()
            },
        }
    }
}

/// The gait model (like mjModel: immutable, shared). Simulations ([`crate::GaitSim`])
/// borrow it.
#[derive(Debug)]
pub struct GaitModel<P: PhysicsModel = MjPhysics> {
    physics: P,
    muscles: MuscleLanes<N_MUSCLES>,
    energy: EnergyLanes<N_MUSCLES>,
    muscle_mass_kg: [f64; N_MUSCLES],
    /// Σ muscle_mass_kg, kg.
    total_muscle_mass_kg: f64,
    /// Mass × timestep of each muscle, kg·s.
    muscle_mass_h: [f64; N_MUSCLES],
    /// LCEOPT of each muscle, m.
    muscle_lce_opt: [f64; N_MUSCLES],
    /// The non-zero tendon coefficients of the physics' paths.
    paths: SparsePaths,
    options: GaitOptions,
}

impl GaitModel<MjPhysics> {
    /// Loads the MJCF at `mjcf` with the muscles of `muscles` (one entry per muscle group,
    /// named as in `models/muscles.json`; both sides get the same parameters).
    ///
    /// # Errors
    /// [`GaitError::Model`] for an MJCF the gait layer cannot use, [`GaitError::Muscle`]
    /// for a missing muscle group, errors of the energy parameters.
    pub fn load(
        mjcf: impl AsRef<Path>,
        muscles: &MuscleSet,
        options: GaitOptions,
    ) -> Result<Self, GaitError> {
        let physics = MjPhysics::from_file(mjcf)?;
        Self::new(physics, muscles, options)
    }

    /// As [`GaitModel::load`] with the MJCF's timestep replaced by `timestep_s`.
    ///
    /// # Errors
    /// As [`GaitModel::load`].
    pub fn load_with_timestep(
        mjcf: impl AsRef<Path>,
        muscles: &MuscleSet,
        options: GaitOptions,
        timestep_s: f64,
    ) -> Result<Self, GaitError> {
        let physics = MjPhysics::from_file_with_timestep(mjcf, timestep_s)?;
        Self::new(physics, muscles, options)
    }

    /// As [`GaitModel::load`] (with the MJCF's timestep, or `timestep_s` if given), with
    /// the contact kind taken from the model file: [`ContactKind::Mujoco`] when it has
    /// MuJoCo heel/toe contact geoms (`models/gait2d-mjcontact.xml`), else the explicit law.
    ///
    /// # Errors
    /// As [`GaitModel::load`].
    pub fn load_matching_contact(
        mjcf: impl AsRef<Path>,
        muscles: &MuscleSet,
        mut options: GaitOptions,
        timestep_s: Option<f64>,
    ) -> Result<Self, GaitError> {
        let physics = match timestep_s {
            Some(dt) => MjPhysics::from_file_with_timestep(mjcf, dt)?,
            None => MjPhysics::from_file(mjcf)?,
        };
        options.contact_kind = if physics.has_engine_foot_contacts() {
            ContactKind::Mujoco
        } else {
            ContactKind::Explicit
        };
        Self::new(physics, muscles, options)
    }

    /// The shipped muscles (`models/muscles.json`).
    ///
    /// # Errors
    /// [`GaitError::Muscle`] if the embedded file does not parse.
    pub fn shipped_muscles() -> Result<MuscleSet, GaitError> {
        metab_muscle::umb03_eight().map_err(|e| GaitError::Muscle {
            muscle: "models/muscles.json".into(),
            what: e.to_string(),
        })
    }

    /// `models/gait2d.xml` with the shipped muscles (`models/muscles.json`) and default
    /// options.
    ///
    /// # Errors
    /// As [`GaitModel::load`].
    pub fn load_default() -> Result<Self, GaitError> {
        Self::load(
            default_model_path(),
            &Self::shipped_muscles()?,
            GaitOptions::default(),
        )
    }
}

impl<P: PhysicsModel> GaitModel<P> {
    /// Builds the model from a physics backend.
    ///
    /// # Errors
    /// As [`GaitModel::load`].
    pub fn new(
        physics: P,
        muscles: &MuscleSet,
        mut options: GaitOptions,
    ) -> Result<Self, GaitError> {
        // Each contact kind needs its own model: the explicit law on a model with MuJoCo
        // heel/toe geoms would count the ground twice, MuJoCo contacts without them none.
        let engine = physics.has_engine_foot_contacts();
        match (options.contact_kind, engine) {
            (ContactKind::Explicit, true) => {
                return Err(GaitError::Model {
                    path: physics.origin().to_string(),
                    what: "has MuJoCo heel/toe contact geoms: use contact kind `mujoco` with it \
                           (the explicit contact law would count the ground twice)"
                        .into(),
                })
            }
            (ContactKind::Mujoco, false) => {
                return Err(GaitError::Model {
                    path: physics.origin().to_string(),
                    what: "has no MuJoCo heel/toe contact geoms: contact kind `mujoco` needs \
                           them (models/gait2d-mjcontact.xml)"
                        .into(),
                })
            }
            _ => {}
        }
        // the body's passive structures are the MJCF's to say (issue #14)
        for (on, mjcf) in options
            .passive
            .coupled
            .iter_mut()
            .zip(physics.passive_coupling())
        {
            *on |= mjcf;
        }
        let mut params = Vec::with_capacity(N_MUSCLES);
        for i in 0..N_MUSCLES {
            let group = MUSCLE_GROUPS[i % 8];
            let p = muscles.get(group).map_err(|e| GaitError::Muscle {
                muscle: muscle_name(i),
                what: e.to_string(),
            })?;
            params.push(*p);
        }
        let muscles: [MuscleParams; N_MUSCLES] = params.try_into().expect("16 muscles");
        let mut energy = Vec::with_capacity(N_MUSCLES);
        let mut muscle_mass_kg = [0.0; N_MUSCLES];
        for i in 0..N_MUSCLES {
            let e =
                MuscleEnergy::new(&muscles[i].energy_params(), &options.energy).map_err(|e| {
                    GaitError::Muscle {
                        muscle: muscle_name(i),
                        what: e.to_string(),
                    }
                })?;
            muscle_mass_kg[i] = e.mass_kg();
            energy.push(e);
        }
        let energy: [MuscleEnergy; N_MUSCLES] = energy.try_into().expect("16 muscles");
        let energy = EnergyLanes::new(energy);
        let total_muscle_mass_kg: f64 = muscle_mass_kg.iter().sum();
        options.body.body_mass_kg = physics.inertia().total_mass();
        options
            .body
            .validate(total_muscle_mass_kg)
            .map_err(|e| GaitError::InvalidOptions(e.to_string()))?;
        let paths = SparsePaths::from_dense(physics.tendon_coef());
        let muscle_mass_h = muscle_mass_kg.map(|m| m * physics.timestep());
        Ok(GaitModel {
            physics,
            muscles: MuscleLanes::new(muscles),
            energy,
            muscle_mass_kg,
            total_muscle_mass_kg,
            muscle_mass_h,
            muscle_lce_opt: muscles.map(|p| p.lce_opt()),
            paths,
            options,
        })
    }

    /// The physics backend.
    pub fn physics(&self) -> &P {
        &self.physics
    }
    /// Parameters of muscle `i` (model order, `names::muscle_name`).
    pub fn muscle(&self, i: usize) -> &MuscleParams {
        &self.muscles.params()[i]
    }
    /// The 16 muscles (model order), stepped together.
    #[inline]
    pub(crate) fn muscles(&self) -> &MuscleLanes<N_MUSCLES> {
        &self.muscles
    }
    /// Compiled energy model of muscle `i`.
    pub fn muscle_energy(&self, i: usize) -> &MuscleEnergy {
        self.energy.model(i)
    }
    /// Compiled energy models of the 16 muscles, evaluated together.
    #[inline]
    pub(crate) fn muscle_energies(&self) -> &EnergyLanes<N_MUSCLES> {
        &self.energy
    }
    /// Mass of muscle `i`, kg (UMB03 Eqs. 5–6 unless the muscle file gives it).
    pub fn muscle_mass_kg(&self, i: usize) -> f64 {
        self.muscle_mass_kg[i]
    }
    /// Mass of each muscle times the timestep, kg·s (what the ledger multiplies the
    /// energy rates in W/kg by).
    #[inline]
    pub(crate) fn muscle_mass_h(&self) -> &[f64; N_MUSCLES] {
        &self.muscle_mass_h
    }
    /// Masses of the 16 muscles, kg.
    #[inline]
    pub(crate) fn muscle_masses_kg(&self) -> &[f64; N_MUSCLES] {
        &self.muscle_mass_kg
    }
    /// LCEOPT of the 16 muscles, m.
    #[inline]
    pub(crate) fn muscle_lce_opt(&self) -> &[f64; N_MUSCLES] {
        &self.muscle_lce_opt
    }
    /// Sum of the 16 muscle masses, kg.
    pub fn total_muscle_mass_kg(&self) -> f64 {
        self.total_muscle_mass_kg
    }
    /// The non-zero tendon coefficients of the paths.
    #[inline]
    pub(crate) fn paths(&self) -> &SparsePaths {
        &self.paths
    }
    /// Body mass, kg (sum of the MJCF body masses).
    pub fn body_mass_kg(&self) -> f64 {
        self.options.body.body_mass_kg
    }
    /// The options.
    pub fn options(&self) -> &GaitOptions {
        &self.options
    }
    /// Timestep, s.
    pub fn timestep(&self) -> f64 {
        self.physics.timestep()
    }
    /// Musculotendon length of muscle `i` at generalised positions `q`, m:
    /// `LMTU = lmtu0 + Σ_j coef_ij·q_j` (constant moment arms).
    pub fn lmtu(&self, i: usize, q: &[f64]) -> f64 {
        let c = &self.physics.tendon_coef()[i];
        self.physics.lmtu0()[i] + (0..NQ).map(|j| c[j] * q[j]).sum::<f64>()
    }
    /// Moment arm of muscle `i` about coordinate `j`, m (`d = −∂LMTU/∂q`; positive when the
    /// muscle's pull increases q).
    pub fn moment_arm(&self, i: usize, j: usize) -> f64 {
        -self.physics.tendon_coef()[i][j]
    }
}
