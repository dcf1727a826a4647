//! # metab-mujoco-muscles: metabolic rate of MuJoCo's own `<muscle>` actuators
//!
//! For models whose actuators are MuJoCo `<muscle>`s (MyoSuite and others), this crate
//! computes each muscle's metabolic rate every step with the energy models of
//! [`metab_energy`] (UMB03 by default; UMB10, UCHIDA16, BHARGAVA04), instead of a sum of
//! squared activations. It reads only `mjModel`/`mjData` (through [`mujoco22`]):
//!
//! * fibre length and velocity from `actuator_length`/`actuator_velocity` and the
//!   muscle's gain parameters (L0 from `lengthrange` and `range`), FISO from MuJoCo's own
//!   force-length curve, FCE from `actuator_force` (less MuJoCo's passive force), the
//!   passive fibre force FPE from MuJoCo's passive force (BHARGAVA04's α takes
//!   FCE + FPE, as OpenSim's probes do; no other model reads it), STIM from `ctrl`, ACT
//!   from `act` ([`muscle`] has the formulas and MuJoCo 2.2.2's quirks);
//! * %FT and mass (or specific tension) per actuator from a small TOML file
//!   ([`MuscleFile`]); defaults with a warning when it is missing;
//! * the velocity basis ([`VmaxBasis`]): how MuJoCo's `vmax` (default 1.5 L0/s) relates
//!   to UMB03's 12 LCEOPT/s coefficients.
//!
//! ## `vmax` and UMB03's 12 LCEOPT/s
//! MuJoCo's force-velocity curve is zero at a shortening speed of `vmax` optimal lengths
//! per second, 1.5 L0/s by default. UMB03's ṼMAX_FT = 12 LCEOPT/s is the same quantity for
//! its Hill muscle (BREL/AREL), and its heat coefficients are defined from it
//! (`αS_ST = 100/ṼMAX_ST`, `αS_FT = 153/ṼMAX_FT`, `αL = 4·αS_ST`, ṼMAX_ST = ṼMAX_FT/2.5).
//! [`VmaxBasis::MuscleModel`] (default) sets ṼMAX_FT to each muscle's `vmax`, so heat
//! depends on the speed relative to that muscle's maximal speed as in UMB03; the
//! shortening/lengthening heat coefficients are then 12/vmax (8 at vmax = 1.5) times
//! UMB03's per L0/s. [`VmaxBasis::Umb03`] keeps 12 LCEOPT/s: for the same motion the
//! shortening/lengthening heat is 8 times smaller, and activation/maintenance heat and
//! work do not change. The arm example prints both totals (`examples/arm.rs`).
//!
//! ```
//! use std::sync::Arc;
//! use metab_mujoco_muscles::{EnergyMeter, MuscleFile, MuscleSet};
//! use mujoco22::{Data, Model};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let xml = r#"
//! <mujoco>
//!   <size njmax="10" nconmax="2" nstack="2000"/>
//!   <option timestep="0.002" gravity="0 0 0"/>
//!   <worldbody>
//!     <body>
//!       <joint name="slide" type="slide" axis="1 0 0" range="-0.05 0.05" limited="true"/>
//!       <geom type="sphere" size="0.02" mass="0.5"/>
//!     </body>
//!   </worldbody>
//!   <actuator>
//!     <muscle name="pull" joint="slide" force="200" lengthrange="-0.05 0.05"/>
//!   </actuator>
//! </mujoco>"#;
//! let model = Arc::new(Model::from_xml_str(xml)?);
//! let file = MuscleFile::from_toml_str(
//!     "[actuators.pull]\nft_percent = 40\nmass_kg = 0.1\n",
//!     "inline.toml",
//! )?;
//! let mut meter = EnergyMeter::new(MuscleSet::new(&model, &file)?);
//! let mut data = Data::new(&model)?;
//! data.ctrl_mut()[0] = 0.8;
//! for _ in 0..250 {
//!     let watts = meter.step(&mut data)?;
//!     assert!(watts > 0.0);
//! }
//! let summary = meter.summary();
//! let pull = &summary.muscles[0];
//! assert_eq!(pull.mass_kg, 0.1);
//! let sum = pull.activation_j + pull.maintenance_j + pull.sl_j + pull.work_j;
//! assert!((sum - pull.total_j).abs() < 1e-9);
//! # Ok(())
//! # }
//! ```

#![warn(missing_docs)]

mod config;
pub mod controls;
mod error;
pub mod muscle;
mod set;

pub use config::{ActuatorEntry, AdapterOptions, Defaults, EntryMass, MuscleFile, VmaxBasis};
pub use controls::ControlSchedule;
pub use error::AdapterError;
pub use muscle::{MuscleActuator, MuscleSample};
pub use set::{EnergyMeter, MuscleSet, MuscleTotals, Summary};
