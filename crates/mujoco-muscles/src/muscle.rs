//! One MuJoCo `<muscle>` actuator seen as a UMB03 muscle: its fibre geometry from MuJoCo's
//! gain parameters, and the energy model's state from `mjData` each step. The formulas are
//! engine-independent and live in [`metab_mujoco_map`] (shared with the MuJoCo 3.x
//! plugin); this module reads them from MuJoCo 2.2 through `mujoco22`, with
//! [`CurveVersion::Mujoco222`].
//!
//! MuJoCo 2.2.2's muscle (`mju_muscleGain`, `engine_util_misc.c`) has a rigid tendon and
//! maps the actuator's `lengthrange` onto the normalised fibre-length `range`
//! (`gainprm[0..2]`, default 0.75–1.05):
//!
//! * optimal length `L0 = (lengthrange[1] − lengthrange[0]) / (range[1] − range[0])`;
//! * normalised fibre length `L = range[0] + (actuator_length − lengthrange[0]) / L0`, so
//!   LCE = L·L0 and LCEOPT = L0 (in the actuator's length unit: m for a tendon with gear 1);
//! * fibre velocity VCE = `actuator_velocity` (= L0·dL/dt), negative while shortening;
//! * peak force `F0 = force`, or `scale / acc0` when `force < 0` (the default);
//! * FISO = MuJoCo's own force-length curve FL(L) (`mju_muscleGain` at zero velocity,
//!   divided by −F0), clamped to [0, 1]: MuJoCo 2.2.2's curve goes *negative* below `lmin`
//!   (its first branch tests `L >= lmin`, the second catches the rest), which later
//!   MuJoCo versions fixed;
//! * FCE = the active (contractile) force: `mju_muscleBias − actuator_force` = `−gain·act`,
//!   i.e. `actuator_force` without MuJoCo's passive (parallel elastic) force, whose work is
//!   stored elastic energy, not metabolic. Clamped at 0 where MuJoCo 2.2.2's negative FL
//!   makes it push;
//! * FPE = MuJoCo's passive force `−mju_muscleBias` (≥ 0): BHARGAVA04's shortening-heat
//!   coefficient α takes FCE + FPE, as OpenSim's Bhargava2004 probes do; the work rate
//!   and the other models use FCE alone;
//! * STIM = `ctrl` and ACT = `act`, both clamped to [0, 1] as MuJoCo's muscle dynamics
//!   clamps them.
//!
//! The mass, when not given, is UMB03's `m = F0/σ·ρ·L0` (Eqs. 5–6) with LCEOPT = L0.

use mujoco22::Model;

pub use metab_mujoco_map::{force_length_2_2_2, passive_2_2_2, MuscleSample};
use metab_mujoco_map::{ActuatorParams, BadInput, CurveVersion, MapError, MappedMuscle};

use metab_energy::EnergyOptions;

use crate::config::{ActuatorEntry, Defaults, VmaxBasis};
use crate::error::AdapterError;

/// A MuJoCo `<muscle>` actuator, compiled for the energy model.
#[derive(Debug, Clone)]
pub struct MuscleActuator {
    /// Actuator id in the model.
    pub id: usize,
    /// Actuator name.
    pub name: String,
    /// Index of its activation in `mjData.act`.
    pub act_index: usize,
    /// Optimal length L0 = LCEOPT, in actuator length units (m for gear-1 tendons).
    pub l0: f64,
    /// Peak active force F0, N (actuator force units).
    pub f0: f64,
    /// MuJoCo's `vmax`, L0/s.
    pub vmax: f64,
    /// Fast-twitch fibres, %.
    pub ft_percent: f64,
    /// Muscle mass, kg.
    pub mass_kg: f64,
    /// ṼMAX_FT the energy model uses for this muscle, LCEOPT/s.
    pub vmax_ft: f64,
    /// Whether the fibre type and mass came from defaults (no entry in the file).
    pub defaulted: bool,
    /// What each step needs, packed together.
    pub(crate) hot: Hot,
}

/// The per-step data of one muscle: its indices in mjData and the engine-independent
/// mapping.
#[derive(Debug, Clone)]
pub(crate) struct Hot {
    pub(crate) id: usize,
    pub(crate) act_index: usize,
    pub(crate) mass_kg: f64,
    map: MappedMuscle,
}

/// MuJoCo's description of an actuator's kinds, for messages.
pub(crate) fn kinds_text(model: &Model, id: usize) -> String {
    match model.actuator_kinds(id) {
        Ok(k) => format!(
            "dynamics {:?}, gain {:?}, bias {:?}",
            k.dynamics, k.gain, k.bias
        ),
        Err(e) => e.to_string(),
    }
}

impl MuscleActuator {
    /// Compiles actuator `id` (which must be a `<muscle>`) with its entry (or the
    /// defaults when `entry` is `None`).
    pub(crate) fn new(
        model: &Model,
        id: usize,
        entry: Option<&ActuatorEntry>,
        defaults: &Defaults,
        energy: &EnergyOptions,
        basis: VmaxBasis,
    ) -> Result<Self, AdapterError> {
        let name = model
            .name(mujoco22::ObjKind::Actuator, id)
            .map_or_else(|| format!("#{id}"), str::to_owned);
        let params = ActuatorParams {
            gainprm: model.actuator_gainprm(id)?,
            biasprm: model.actuator_biasprm(id)?,
            lengthrange: model.actuator_lengthrange(id)?,
            acc0: model.actuator_acc0(id)?,
        };
        let act_index = model
            .actuator_act_index(id)?
            .ok_or_else(|| AdapterError::Field {
                actuator: name.clone(),
                field: "act",
                problem: "has no activation state in this model".into(),
            })?;
        let map = MappedMuscle::new(
            &params,
            entry,
            defaults,
            energy,
            basis,
            CurveVersion::Mujoco222,
        )
        .map_err(|e| match e {
            MapError::Field { field, problem } => AdapterError::Field {
                actuator: name.clone(),
                field,
                problem,
            },
            MapError::Energy(source) => AdapterError::Energy {
                actuator: name.clone(),
                source,
            },
            other => AdapterError::Config {
                origin: name.clone(),
                message: other.to_string(),
            },
        })?;
        Ok(MuscleActuator {
            id,
            act_index,
            l0: map.l0,
            f0: map.f0,
            vmax: map.vmax,
            ft_percent: map.ft_percent,
            mass_kg: map.mass_kg,
            vmax_ft: map.vmax_ft,
            defaulted: entry.is_none(),
            hot: Hot {
                id,
                act_index,
                mass_kg: map.mass_kg,
                map,
            },
            name,
        })
    }

    /// The engine-independent mapping of this muscle.
    pub fn mapping(&self) -> &MappedMuscle {
        &self.hot.map
    }

    /// Normalised fibre length L from the actuator length (MuJoCo's formula).
    #[inline]
    pub fn normalised_length(&self, actuator_length: f64) -> f64 {
        self.hot.map.normalised_length(actuator_length)
    }

    /// MuJoCo's force-length value FL at an actuator length, unclamped: MuJoCo 2.2.2's
    /// curve ([`force_length_2_2_2`]; equal to `mju_muscleGain` at zero velocity over
    /// −F0, as the tests check against the library).
    #[inline]
    pub fn force_length(&self, actuator_length: f64) -> f64 {
        self.hot.map.force_length(actuator_length)
    }

    /// MuJoCo's passive force at an actuator length (≤ 0, actuator force units):
    /// MuJoCo 2.2.2's curve ([`passive_2_2_2`], equal to `mju_muscleBias`).
    #[inline]
    pub fn passive_force(&self, actuator_length: f64) -> f64 {
        self.hot.map.passive_force(actuator_length)
    }

    /// The actuator length at normalised fibre length `l` (the inverse of
    /// [`MuscleActuator::normalised_length`]).
    pub fn actuator_length_at(&self, l: f64) -> f64 {
        self.hot.map.actuator_length_at(l)
    }

    /// `mju_muscleGain` itself at an actuator length and velocity (for checks).
    pub fn mujoco_gain(&self, actuator_length: f64, actuator_velocity: f64) -> f64 {
        let p = &self.hot.map.params;
        mujoco22::muscle_gain(
            actuator_length,
            actuator_velocity,
            p.lengthrange,
            p.acc0,
            &p.gainprm,
        )
    }

    /// `mju_muscleBias` itself at an actuator length (for checks).
    pub fn mujoco_bias(&self, actuator_length: f64) -> f64 {
        let p = &self.hot.map.params;
        mujoco22::muscle_bias(actuator_length, p.lengthrange, p.acc0, &p.biasprm)
    }

    /// The energy model's state and rates from the actuator's quantities (the same as
    /// [`MuscleSet::evaluate`](crate::MuscleSet::evaluate) computes from mjData).
    ///
    /// # Errors
    /// [`AdapterError::NotFinite`] naming the actuator and quantity.
    pub fn sample(
        &self,
        ctrl: f64,
        act: f64,
        actuator_length: f64,
        actuator_velocity: f64,
        actuator_force: f64,
    ) -> Result<MuscleSample, AdapterError> {
        let mut out = MuscleSample::default();
        self.hot
            .sample_into(
                ctrl,
                act,
                actuator_length,
                actuator_velocity,
                actuator_force,
                &mut out,
            )
            .map_err(|BadInput(field, value)| AdapterError::NotFinite {
                actuator: self.name.clone(),
                field,
                value,
                time: f64::NAN,
            })?;
        Ok(out)
    }
}

impl Hot {
    /// The sample from the actuator's quantities, into `out`; `Err` names a non-finite
    /// input (`out` untouched). Where the bias parameters differ from the gain
    /// parameters (never for a `<muscle>`), the passive force is MuJoCo's own
    /// `mju_muscleBias`.
    #[inline]
    pub(crate) fn sample_into(
        &self,
        ctrl: f64,
        act: f64,
        length: f64,
        velocity: f64,
        force: f64,
        out: &mut MuscleSample,
    ) -> Result<(), BadInput> {
        if self.map.bias_differs() {
            let p = &self.map.params;
            let passive = mujoco22::muscle_bias(length, p.lengthrange, p.acc0, &p.biasprm);
            self.map
                .sample_with_passive(ctrl, act, length, velocity, force, passive, out)
        } else {
            self.map
                .sample_into(ctrl, act, length, velocity, force, out)
        }
    }
}
