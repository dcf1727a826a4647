//! # metab-energy: the UMB03 muscle energy-rate model and its later variants
//!
//! Umberger, Gerritsen & Martin (2003), *A model of human muscle energy expenditure*,
//! Computer Methods in Biomechanics and Biomedical Engineering 6(2):99–111 ("UMB03").
//!
//! Pure functions of one muscle state: activation heat, maintenance heat,
//! shortening/lengthening heat and CE work rate, in W per kg of muscle, plus the
//! whole-body sum used for walking. No MuJoCo, no I/O; parameters are serde structs.
//!
//! # Models
//! [`EnergyOptions::model`] selects one [`EnergyModel`] on the same [`MuscleState`], with
//! the same [`EnergyRates`] breakdown:
//! - [`EnergyModel::Umb03`] (default): the 2003 paper, [`heat`];
//! - [`EnergyModel::Umb10`]: Umberger (2010), [`umb10`];
//! - [`EnergyModel::Uchida16`]: OpenSim's Umberger2010 probe at its defaults, [`uchida16`];
//! - [`EnergyModel::Bhargava04`]: Bhargava, Pandy & Anderson (2004), [`bhargava04`]; its
//!   force-dependent shortening heat needs FMAX ([`EnergyParams::with_fmax_n`]). Its
//!   shortening-heat coefficient α scales with the fibre's active + passive force
//!   `FCE + FPE`, as OpenSim's Bhargava2004 probes do, when the passive fibre force
//!   [`MuscleState::fpe`] is given (0, the default, leaves FCE alone); its work rate is of
//!   FCE. No other model reads FPE.
//!
//! UCHIDA16's recruited slow fraction is 1 at zero excitation for every muscle, all-fast
//! ones included, as OpenSim's Umberger2010 probe and `energy-variants.md` take it
//! ([`uchida16::recruited_slow_fraction`]).
//!
//! Each has a C¹ smooth form for gradient-based optimisers ([`EnergyOptions::smoothing`],
//! [`smooth`]) that tends to the exact one as its sharpness b grows.
//!
//! A simulation compiles one [`MuscleEnergy`] per muscle once; [`EnergyLanes`] evaluates
//! all of them per step over arrays ([`LaneStates`] → [`LaneRates`]), bit for bit as
//! [`MuscleEnergy::rates`] each.
//!
//! Conventions: SI units; the CE velocity is **negative while shortening**; rates are
//! W/kg of muscle unless a name says W.
//!
//! Every ambiguity of the paper is a named option in [`EnergyOptions`] with the default of
//! the project's spec: the resting floor on heat ([`HeatFloor`]) and the slow-twitch
//! shortening-heat cap ([`SlowTwitchCap`]).
//!
//! ```
//! use metab_energy::{rates, EnergyOptions, EnergyParams, MuscleMass, MuscleState};
//!
//! // Soleus (20 % FT), fully active, shortening at 12 LCEOPT/s, anaerobic (S = 1).
//! let soleus = EnergyParams::new(20.0, MuscleMass::from_fmax(3000.0, 0.055))?;
//! let state = MuscleState {
//!     stim: 1.0, act: 1.0, lce: 0.055, lce_opt: 0.055,
//!     vce: -12.0 * 0.055, fce: 0.0, fiso: 1.0, fpe: 0.0,
//! };
//! let r = rates(&soleus, &EnergyOptions::anaerobic(), &state);
//! // hAM 50.6 + ST heat capped at 100 W/kg, weighted 0.8 + FT 0.2·12.75·12.
//! assert!((r.heat() - 161.2).abs() < 1e-9);
//! assert_eq!(r.total, r.activation_heat + r.maintenance_heat + r.sl_heat + r.work_rate);
//!
//! // The same state under Umberger (2010) and its smooth form (b = 1000).
//! use metab_energy::{EnergyModel, MuscleEnergy};
//! let umb10 = EnergyOptions::anaerobic().with_model(EnergyModel::Umb10);
//! let exact = MuscleEnergy::new(&soleus, &umb10)?.rates(&state);
//! let smooth = MuscleEnergy::new(&soleus, &umb10.with_smoothing(1000.0))?.rates(&state);
//! assert!((exact.heat() - 161.2).abs() < 1e-9); // UMB10 shortens like UMB03
//! assert!((smooth.total - exact.total).abs() < 0.1);
//! # Ok::<(), metab_energy::EnergyError>(())
//! ```

#![warn(missing_docs)]

pub mod bhargava04;
mod body;
mod error;
pub mod heat;
mod lanes;
pub mod limits;
mod options;
mod params;
mod pow;
mod rates;
pub mod smooth;
mod state;
pub mod uchida16;
pub mod umb10;
mod umberger;

pub use body::{WholeBody, NON_MUSCLE_RATE_W_PER_KG};
pub use error::EnergyError;
pub use lanes::{EnergyLanes, LaneRates, LaneStates};
pub use options::{
    Bhargava04Shortening, EnergyModel, EnergyOptions, HeatFloor, SlowTwitchCap, Smoothing,
};
pub use params::{
    muscle_mass_kg, EnergyParams, MuscleMass, MUSCLE_DENSITY_KG_PER_M3, SPECIFIC_TENSION_PA,
};
pub use pow::RECIP_1_PLUS_K_64;
pub use rates::{rates, EnergyRates, MuscleEnergy};
pub use state::MuscleState;
