//! # metab-mujoco-map: a MuJoCo muscle actuator as the energy model sees it
//!
//! The engine-independent half of metab's MuJoCo adapters: plain numbers in (an
//! actuator's `gainprm`, `biasprm`, `lengthrange`, `acc0`, and each step its `ctrl`,
//! `act`, `actuator_length`, `actuator_velocity`, `actuator_force`), the energy model's
//! [`MuscleState`] and [`EnergyRates`] out. No MuJoCo dependency: the MuJoCo 2.2 adapter
//! (`metab-mujoco-muscles`, through `mujoco22`) and the MuJoCo 3.x engine plugin
//! (`metab-mujoco-plugin`, through mujoco-rs) both read their engine's arrays and call
//! [`MappedMuscle::sample_into`].
//!
//! MuJoCo's muscle (`mju_muscleGain`/`mju_muscleBias`) has a rigid tendon and maps the
//! actuator's `lengthrange` onto the normalised fibre-length `range` (`gainprm[0..2]`,
//! default 0.75–1.05):
//!
//! * optimal length `L0 = (lengthrange[1] − lengthrange[0]) / (range[1] − range[0])`;
//! * normalised fibre length `L = range[0] + (actuator_length − lengthrange[0]) / L0`, so
//!   LCE = L·L0 and LCEOPT = L0 (in the actuator's length unit: m for a tendon with gear 1);
//! * fibre velocity VCE = `actuator_velocity` (= L0·dL/dt), negative while shortening;
//! * peak force `F0 = force`, or `scale / acc0` when `force < 0` (the default);
//! * FISO = MuJoCo's own force-length curve FL(L), clamped to [0, 1];
//! * FCE = the active force `mju_muscleBias − actuator_force` = `−gain·act`, i.e.
//!   `actuator_force` without MuJoCo's passive (parallel elastic) force, whose work is
//!   stored elastic energy, not metabolic; clamped at 0;
//! * STIM = `ctrl` and ACT = `act`, both clamped to [0, 1] as MuJoCo's muscle dynamics
//!   clamps them.
//!
//! ## The engines' curves ([`CurveVersion`])
//! MuJoCo 2.2.2's force-length curve goes *negative* below `lmin` (its first branch tests
//! `lmin ≤ L ≤ a`, the second catches any `L ≤ 1`); MuJoCo 3.x returns 0 outside
//! `[lmin, lmax]` (checked against the 3.17 wheel's `mju_muscleGain` by the plugin's
//! Python test). Between `lmin` and `lmax`, and the passive curve everywhere, the two
//! agree. So the two engines give the same energy except while a fibre is shorter than
//! `lmin`, where 2.2.2 *pushes* (FCE clamped to 0 here, [`MuscleSample::clamped`]) and
//! 3.x gives no force.
//!
//! The mass, when not given, is UMB03's `m = F0/σ·ρ·L0` (Eqs. 5–6) with LCEOPT = L0.
//!
//! ```
//! use metab_energy::EnergyOptions;
//! use metab_mujoco_map::{
//!     ActuatorEntry, ActuatorParams, CurveVersion, Defaults, EntryMass, MappedMuscle,
//!     MuscleSample, VmaxBasis,
//! };
//!
//! // A default MuJoCo <muscle> (range 0.75-1.05, force 200 N, vmax 1.5) over 0.03 m.
//! let prm = [0.75, 1.05, 200.0, 1.0, 0.5, 1.6, 1.5, 1.3, 1.2, 0.0];
//! let params = ActuatorParams { gainprm: prm, biasprm: prm, lengthrange: [0.1, 0.13], acc0: 10.0 };
//! let entry = ActuatorEntry { ft_percent: 40.0, mass: EntryMass::Kg(0.1) };
//! let m = MappedMuscle::new(&params, Some(&entry), &Defaults::default(),
//!     &EnergyOptions::default(), VmaxBasis::MuscleModel, CurveVersion::Mujoco3)?;
//! assert!((m.l0 - 0.1).abs() < 1e-12); // L0 = 0.03 m / (1.05 - 0.75)
//!
//! // One step of mjData: ctrl, act, actuator_length (optimal), velocity, force.
//! let mut s = MuscleSample::default();
//! m.sample_into(1.0, 1.0, m.actuator_length_at(1.0), 0.0, -200.0, &mut s)
//!     .expect("finite inputs");
//! assert!(s.power_w > 0.0 && s.state.fiso > 0.99);
//! # Ok::<(), metab_mujoco_map::MapError>(())
//! ```

#![warn(missing_docs)]

mod curve;
mod file;
mod muscle;

pub use curve::{force_length_2_2_2, force_length_3, passive_2_2_2, CurveVersion, MJ_MINVAL};
pub use file::{AdapterOptions, FileError, MuscleTable};
pub use muscle::{
    ActuatorEntry, ActuatorParams, BadInput, Defaults, EntryMass, MapError, MappedMuscle,
    MuscleSample, VmaxBasis, GAIN_PARAMS,
};

pub use metab_energy::{EnergyRates, MuscleState};
