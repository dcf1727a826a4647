//! # metab-muscle: the UMB03 Hill-type muscle
//!
//! The contractile element (CE) and series elastic element (SEE) of van Soest & Bobbert
//! (1993), with the changes of Umberger, Gerritsen & Martin (2003) ("UMB03"):
//! fibre-type-dependent Hill constants AREL and BREL (UMB03 Eqs. 1–2), the activation
//! scaling `AFACTOR = ACT^−0.3` of AREL, fibre-type-dependent activation and deactivation
//! time constants (UMB03 Eqs. 3–4, or the Table I values), first-order activation dynamics
//! and a non-zero minimum active state. No parallel elastic element: UMB03 lumps passive
//! effects at the joints.
//!
//! * [`MuscleSpec`] (serde) → [`MuscleParams`] (validated, derived constants precomputed);
//!   state ([`MuscleState`]: ACT, LCE) is kept apart.
//! * [`derivative`]: explicit dACT/dt and dLCE/dt, dLCE/dt from the SEE force through the
//!   inverted force-velocity relation.
//! * [`step_implicit`]: backward-Euler step for simulations at dt = 0.5–2 ms, stable where
//!   the explicit derivative is stiff; returns VCE, FCE and FISO for the energy model
//!   ([`StepOutput::energy_state`], [`MuscleParams::energy_params`]).
//! * [`MuscleLanes`]: the implicit step of N muscles at once for a simulation (their
//!   constants by lane, states in place, outputs as arrays, [`LaneOutput`]), bit for bit
//!   as [`step_implicit_memo`] muscle by muscle.
//! * [`umb03_eight`]: the eight muscles of the UMB03 gait model from `models/muscles.json`;
//!   [`MuscleSet::from_path`] loads any such file.
//!
//! Conventions: SI units; the CE velocity is **negative while shortening**; normalised
//! forces are `FCE/(ACT·FMAX)` and normalised velocities are in LCEOPT/s.
//!
//! ```
//! use metab_muscle::{derivative, step_implicit, umb03_eight, ImplicitOptions, MuscleState};
//!
//! let set = umb03_eight()?;
//! let soleus = set.get("soleus")?;
//! // Fully active at LCEOPT with a slack tendon: the CE shortens at 12 LCEOPT/s.
//! let state = MuscleState::new(1.0, soleus.lce_opt());
//! let d = derivative(soleus, &state, soleus.lce_opt() + soleus.lslack(), 1.0)?;
//! assert!((d.lce_dot + 12.0 * soleus.lce_opt()).abs() < 1e-12);
//!
//! // Isometric at ACT = 0.5: the CE force is ACT·FISO·FMAX and the state stays put.
//! let lmtu = 0.30;
//! let start = MuscleState::isometric(soleus, lmtu, 0.5)?;
//! let step = step_implicit(soleus, &start, lmtu, 0.5, 1e-3, &ImplicitOptions::default())?;
//! assert!((step.fce - 0.5 * step.fiso * soleus.fmax()).abs() < 1e-6);
//! assert!(step.vce.abs() < 1e-9);
//!
//! // What the energy model needs for this step.
//! let rates = metab_energy::rates(
//!     &soleus.energy_params(),
//!     &metab_energy::EnergyOptions::aerobic(),
//!     &step.energy_state(soleus),
//! );
//! assert!(rates.total > 0.0);
//! # Ok::<(), metab_muscle::MuscleError>(())
//! ```

#![warn(missing_docs)]

pub mod activation;
mod energy;
mod error;
pub mod force_length;
pub mod force_velocity;
pub mod implicit;
mod lanes;
mod params;
pub mod presets;
pub mod see;
mod state;

pub use energy::energy_state;
pub use error::MuscleError;
pub use force_velocity::ForceVelocity;
pub use implicit::{
    step_implicit, step_implicit_from_guess, step_implicit_memo, ImplicitOptions, StepMemo,
    StepOutput,
};
pub use lanes::{step_implicit_batch, LaneOutput, MuscleLanes, SELECT_FIRST};
pub use params::{
    MuscleParams, MuscleSpec, TableITimeConstants, TimeConstantRule, DEFAULT_ACT_MIN,
    DEFAULT_ECC_LINEAR_FROM, DEFAULT_FASYMPT, DEFAULT_FISO_MIN, DEFAULT_SEE_STRAIN_AT_FMAX,
    DEFAULT_SLOPFAC, DEFAULT_WIDTH, VMAX_LCEOPT_PER_S,
};
pub use presets::{umb03_eight, MuscleSet, NamedMuscle, UMB03_MUSCLE_NAMES};
pub use state::{derivative, Derivative, MuscleState};
