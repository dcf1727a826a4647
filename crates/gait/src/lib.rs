//! # metab-gait: the planar 9-DOF, 16-muscle gait model
//!
//! The gait2d model (Gerritsen et al. 1998 lineage; seven segments, nine degrees of
//! freedom, eight muscles per leg with constant moment arms) in MuJoCo 2.2.2
//! (`models/gait2d.xml`), driven by UMB03 Hill muscles (crate `metab-muscle`) and booked
//! with the UMB03 energy model (crate `metab-energy`): whole-body rate = Σ muscles + 1.2
//! W/kg × non-muscle mass, S = 1.5, cost of transport per metre of centre-of-mass travel.
//!
//! * [`GaitModel`] (immutable, `Sync`, like mjModel): MJCF + muscle parameters + options.
//! * [`GaitSim`] (mutable, like mjData): MuJoCo state, 16 muscle states, energy ledger;
//!   [`GaitSim::step`] runs step1 → muscles (implicit LCE) → tendon forces → passive
//!   moments and contact → energy → step2 (see the `sim` module docs).
//! * [`simulate`]: one [`StepParams`] (initial state + 16 three-block excitations, the
//!   file format of `metab walk simulate`) → [`Outcome`] (distance, speed, W/kg, CoT,
//!   per-muscle energy, falls, non-foot contact, final state, optional trajectory).
//! * [`mirror`]: left/right swap of a state, for the optimiser's periodicity term.
//! * [`calibration`]: Winter's normal gait through the muscle paths (operating ranges,
//!   active fibre lengths inside Perry's EMG windows, isometric joint strengths);
//!   [`muscle_sets`]: the named muscle parameter sets.
//! * [`metrics`]: gait metrics of a step (step length, double support, peak angles, Winter
//!   correlation, GRF peaks, activity against Perry's EMG timing, [`emg`]).
//! * [`physics`]: the narrow engine interface; [`mj`] implements it for MuJoCo 2.2.2.
//!
//! Ground contact is the explicit heel/toe law of Ackermann & van den Bogert (2010),
//! solved velocity-implicitly each step ([`contact`]): with its friction regularisation
//! (0.01 m/s) an explicit application chatters at any practical timestep.
//!
//! ```
//! use metab_gait::{simulate, GaitModel, SimOptions, StepParams};
//!
//! let model = GaitModel::load_default()?;
//! let params = StepParams::from_path(concat!(
//!     env!("CARGO_MANIFEST_DIR"),
//!     "/../../models/walk-example.json"
//! ))?;
//! let out = simulate(&model, &params, &SimOptions { duration_s: Some(0.1), ..Default::default() })?;
//! assert!(out.distance_m > 0.0);
//! // whole body = 16 muscles + 1.2 W/kg of non-muscle tissue
//! let muscles: f64 = out.muscles.iter().map(|m| m.energy.total_j).sum();
//! assert!((out.metabolic_energy_j - muscles - out.non_muscle_energy_j).abs() < 1e-9);
//! assert!((out.metabolic_rate_w_per_kg - out.metabolic_energy_j / (75.0 * out.duration_s)).abs() < 1e-12);
//! # Ok::<(), metab_gait::GaitError>(())
//! ```

#![warn(missing_docs)]
// Index loops over the fixed-size arrays of the 9 coordinates and 16 muscles read like the
// equations they implement (sums over j, muscles i); iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

pub mod body_models;
pub mod calibration;
pub mod contact;
pub mod data;
pub mod emg;
mod error;
pub mod excitation;
pub mod initial;
pub mod metrics;
pub mod mj;
mod model;
pub mod muscle_sets;
pub mod names;
pub mod params;
pub mod passive;
pub mod passive_re;
mod paths;
pub mod physics;
pub mod planar;
mod sim;
mod simulate;
pub mod winter;

pub use error::GaitError;
pub use excitation::BlockExcitation;
pub use model::{
    default_model_path, mjcontact_model_path, ContactKind, GaitModel, GaitOptions,
    DEFAULT_MODEL_PATH, MJCONTACT_MODEL_PATH,
};
pub use params::{InitialState, SimOptions, StepParams, DEFAULT_GRF_LIMIT_BW};
pub use sim::{mirror, EnergyLedger, GaitSim, GaitState, MuscleLedger, StepReport};
pub use simulate::{
    simulate, FootEvents, GroundTouch, MuscleEnergyReport, Outcome, Trajectory,
    FOOT_CONTACT_FORCE_N, POINT_LOADED_N,
};
