//! One MuJoCo muscle actuator compiled for the energy model, from plain numbers.

use metab_energy::{
    EnergyOptions, EnergyParams, EnergyRates, MuscleEnergy, MuscleMass, MuscleState,
    MUSCLE_DENSITY_KG_PER_M3, SPECIFIC_TENSION_PA,
};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::curve::{passive_2_2_2, Curve, CurveVersion, MJ_MINVAL};

/// MuJoCo's `mjNGAIN` = `mjNBIAS` (10 in 2.2 and 3.x): the length of `gainprm`/`biasprm`.
pub const GAIN_PARAMS: usize = 10;

/// How the energy model's velocity coefficients relate to a MuJoCo muscle's `vmax`.
///
/// MuJoCo's `<muscle>` force-velocity curve reaches zero force at a shortening speed of
/// `vmax` optimal lengths per second (`V = vel / (L0·vmax) = −1`; default `vmax = 1.5`).
/// UMB03's shortening-heat coefficients are defined relative to its own Hill model's
/// maximal speed `ṼMAX_FT = BREL/AREL = 12 LCEOPT/s` (`ṼMAX_ST = ṼMAX_FT/2.5`):
/// `αS_ST = 100/ṼMAX_ST`, `αS_FT = 153/ṼMAX_FT`, `αL = 4·αS_ST` W/kg per LCEOPT/s, so the
/// slow-twitch heat reaches its 100 W/kg cap at ṼMAX_ST and the fast-twitch heat 153 W/kg
/// at ṼMAX_FT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VmaxBasis {
    /// `ṼMAX_FT` = the muscle's own MuJoCo `vmax` (`ṼMAX_ST = vmax/2.5`): heat depends on
    /// speed relative to the speed at which *this* muscle's force vanishes, as UMB03 (and
    /// UCHIDA16's "ṼMAX from the muscle model") intend. With MuJoCo's default vmax = 1.5
    /// the shortening and lengthening heat coefficients are 12/1.5 = 8 times UMB03's per
    /// L0/s. Default.
    #[default]
    MuscleModel,
    /// `ṼMAX_FT` from the energy options (12 LCEOPT/s unless `[energy] vmax_ft` says
    /// otherwise), ignoring MuJoCo's vmax: UMB03's coefficients per L0/s as published. A
    /// default MuJoCo muscle never shortens faster than 1.5 L0/s, so it gets at most
    /// 1.5/4.8 ≈ 31 % of the slow-twitch cap and 1.5/12 = 12.5 % of the fast-twitch
    /// maximum: shortening and lengthening heat are 8 times smaller than with
    /// [`VmaxBasis::MuscleModel`] for the same motion. Activation and maintenance heat,
    /// work, and BHARGAVA04 (whose heat is force × velocity in m/s) do not depend on it.
    Umb03,
}

/// `[defaults]`: used for muscles without an entry, and for the mass of entries that give
/// neither `mass_kg` nor `specific_tension_pa`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Defaults {
    /// Fast-twitch fibres, %. Default 50 (a mixed muscle).
    pub ft_percent: f64,
    /// Specific tension σ, Pa: mass = F0/σ·ρ·L0 (UMB03 Eqs. 5–6). Default 0.25 MPa.
    pub specific_tension_pa: f64,
    /// Muscle density ρ, kg/m³. Default 1059.7.
    pub density_kg_per_m3: f64,
}

impl Default for Defaults {
    fn default() -> Self {
        Defaults {
            ft_percent: 50.0,
            specific_tension_pa: SPECIFIC_TENSION_PA,
            density_kg_per_m3: MUSCLE_DENSITY_KG_PER_M3,
        }
    }
}

/// How an entry gives the muscle's mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EntryMass {
    /// The mass, kg.
    Kg(f64),
    /// From F0 and L0 with this specific tension, Pa (and the default density).
    SpecificTension(f64),
    /// From F0 and L0 with `[defaults]`.
    Default,
}

/// One actuator's fibre type and mass, checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorEntry {
    /// Fast-twitch fibres, % (0–100).
    pub ft_percent: f64,
    /// The mass.
    pub mass: EntryMass,
}

/// What MuJoCo's compiled model says of one muscle actuator (`mjModel` fields).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorParams {
    /// `actuator_gainprm`: range\[2\], force, scale, lmin, lmax, vmax, fpmax, fvmax.
    pub gainprm: [f64; GAIN_PARAMS],
    /// `actuator_biasprm` (a `<muscle>` repeats its gain parameters here).
    pub biasprm: [f64; GAIN_PARAMS],
    /// `actuator_lengthrange`.
    pub lengthrange: [f64; 2],
    /// `actuator_acc0`.
    pub acc0: f64,
}

/// Parameters MuJoCo or the energy model cannot use, naming the field.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MapError {
    /// A MuJoCo parameter (`range`, `lengthrange`, `force`, `vmax`) that gives no muscle.
    #[error("`{field}` {problem}")]
    Field {
        /// The MJCF attribute.
        field: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// The energy model refused the fibre type, mass or options.
    #[error(transparent)]
    Energy(#[from] metab_energy::EnergyError),
}

/// A non-finite input of [`MappedMuscle::sample_into`]: the mjData field and its value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BadInput(pub &'static str, pub f64);

/// One muscle's state and energy rates at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleSample {
    /// The energy model's input (STIM, ACT, LCE, LCEOPT, VCE, FCE, FISO, FPE).
    pub state: MuscleState,
    /// Energy-rate breakdown, W/kg of muscle.
    pub rates: EnergyRates,
    /// Total metabolic power of the muscle, W.
    pub power_w: f64,
    /// Whether FISO or FCE was clamped because the engine's force-length curve is
    /// negative here (MuJoCo 2.2.2, L below `lmin`).
    pub clamped: bool,
}

impl Default for MuscleSample {
    /// A resting muscle at optimal length 1 (a placeholder before the first step).
    fn default() -> Self {
        MuscleSample {
            state: MuscleState {
                stim: 0.0,
                act: 0.0,
                lce: 1.0,
                lce_opt: 1.0,
                vce: 0.0,
                fce: 0.0,
                fiso: 1.0,
                fpe: 0.0,
            },
            rates: EnergyRates::default(),
            power_w: 0.0,
            clamped: false,
        }
    }
}

/// A MuJoCo muscle actuator compiled for the energy model: its fibre geometry from the
/// gain parameters, its fibre type and mass, and the energy model's constants.
#[derive(Debug, Clone)]
pub struct MappedMuscle {
    /// The model's parameters it was compiled from.
    pub params: ActuatorParams,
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
    bias_l0: f64,
    f0_bias: f64,
    lr0: f64,
    range0: f64,
    inv_l0: f64,
    curve: Curve,
    /// Whether the bias parameters differ from the gain parameters (never for a
    /// `<muscle>`, whose compiler copies them): the passive force is then MuJoCo's bias
    /// formula on `biasprm` ([`MappedMuscle::passive_force`]).
    bias_differs: bool,
    energy: MuscleEnergy,
}

fn field(field: &'static str, problem: String) -> MapError {
    MapError::Field { field, problem }
}

impl MappedMuscle {
    /// Compiles a muscle from MuJoCo's parameters with its entry (or `defaults` when
    /// `entry` is `None`), the energy options, the velocity basis and the engine's curve.
    ///
    /// # Errors
    /// [`MapError::Field`] naming `range`, `lengthrange`, `force` or `vmax`;
    /// [`MapError::Energy`] for a fibre type, mass or option the energy model refuses.
    pub fn new(
        params: &ActuatorParams,
        entry: Option<&ActuatorEntry>,
        defaults: &Defaults,
        energy: &EnergyOptions,
        basis: VmaxBasis,
        version: CurveVersion,
    ) -> Result<Self, MapError> {
        let ActuatorParams {
            gainprm,
            biasprm,
            lengthrange,
            acc0,
        } = *params;
        let (range0, range1) = (gainprm[0], gainprm[1]);
        if !(range1 - range0).is_finite() || range1 <= range0 {
            return Err(field(
                "range",
                format!("[{range0}, {range1}] is empty: L0 is undefined"),
            ));
        }
        let width = lengthrange[1] - lengthrange[0];
        if !width.is_finite() || width <= 0.0 {
            return Err(field(
                "lengthrange",
                format!(
                    "[{}, {}] is empty: MuJoCo found no length range (set lengthrange or \
                     the joint/tendon ranges in the MJCF)",
                    lengthrange[0], lengthrange[1]
                ),
            ));
        }
        let l0 = width / (range1 - range0);
        let f0 = if gainprm[2] < 0.0 {
            gainprm[3] / acc0.max(MJ_MINVAL)
        } else {
            gainprm[2]
        };
        if !f0.is_finite() || f0 <= 0.0 {
            return Err(field("force", format!("peak force F0 = {f0} N is not > 0")));
        }
        let bias_width = biasprm[1] - biasprm[0];
        let bias_l0 = width / bias_width.max(MJ_MINVAL);
        let f0_bias = if biasprm[2] < 0.0 {
            biasprm[3] / acc0.max(MJ_MINVAL)
        } else {
            biasprm[2]
        };
        let vmax = gainprm[6];
        if !vmax.is_finite() || vmax <= 0.0 {
            return Err(field("vmax", format!("= {vmax} must be > 0")));
        }
        let (ft_percent, mass) = match entry {
            Some(e) => (
                e.ft_percent,
                match e.mass {
                    EntryMass::Kg(m) => MuscleMass::Kg(m),
                    EntryMass::SpecificTension(s) => MuscleMass::FromFmax {
                        fmax_n: f0,
                        lce_opt_m: l0,
                        specific_tension_pa: s,
                        density_kg_per_m3: defaults.density_kg_per_m3,
                    },
                    EntryMass::Default => from_defaults(f0, l0, defaults),
                },
            ),
            None => (defaults.ft_percent, from_defaults(f0, l0, defaults)),
        };
        let energy_params = EnergyParams::new(ft_percent, mass).and_then(|p| p.with_fmax_n(f0))?;
        let opts = match basis {
            VmaxBasis::MuscleModel => EnergyOptions {
                vmax_ft: vmax,
                ..*energy
            },
            VmaxBasis::Umb03 => *energy,
        };
        let compiled = MuscleEnergy::new(&energy_params, &opts)?;
        Ok(MappedMuscle {
            params: *params,
            l0,
            f0,
            vmax,
            ft_percent,
            mass_kg: energy_params.mass_kg(),
            vmax_ft: opts.vmax_ft,
            bias_l0,
            f0_bias,
            lr0: lengthrange[0],
            range0,
            inv_l0: 1.0 / l0,
            curve: Curve::new(gainprm[4], gainprm[5], biasprm[7], version),
            bias_differs: gainprm[..9] != biasprm[..9],
            energy: compiled,
        })
    }

    /// Whether the bias parameters differ from the gain parameters (a `<general>`
    /// actuator with muscle gain and bias set apart; never a `<muscle>`).
    pub fn bias_differs(&self) -> bool {
        self.bias_differs
    }

    /// Normalised fibre length L from the actuator length (MuJoCo's formula).
    #[inline]
    pub fn normalised_length(&self, actuator_length: f64) -> f64 {
        self.range0 + (actuator_length - self.params.lengthrange[0]) / self.l0
    }

    /// The engine's force-length value FL at an actuator length, unclamped.
    #[inline]
    pub fn force_length(&self, actuator_length: f64) -> f64 {
        self.curve
            .force_length(self.normalised_length(actuator_length))
    }

    /// MuJoCo's passive force at an actuator length (≤ 0, actuator force units), from
    /// the bias parameters (`mju_muscleBias`'s formula).
    #[inline]
    pub fn passive_force(&self, actuator_length: f64) -> f64 {
        let b = &self.params.biasprm;
        let l = b[0] + (actuator_length - self.params.lengthrange[0]) / self.bias_l0;
        -self.f0_bias * passive_2_2_2(l, b[5], b[7])
    }

    /// The actuator length at normalised fibre length `l` (the inverse of
    /// [`MappedMuscle::normalised_length`]).
    pub fn actuator_length_at(&self, l: f64) -> f64 {
        self.params.lengthrange[0] + (l - self.range0) * self.l0
    }

    /// The sample from the actuator's quantities of one instant, into `out`, with
    /// MuJoCo's passive force worked out here.
    ///
    /// # Errors
    /// [`BadInput`] naming the first non-finite input (`out` untouched).
    #[inline]
    pub fn sample_into(
        &self,
        ctrl: f64,
        act: f64,
        length: f64,
        velocity: f64,
        force: f64,
        out: &mut MuscleSample,
    ) -> Result<(), BadInput> {
        let l = self.fibre_length(length);
        let passive = self.own_passive(length, l);
        self.finish(ctrl, act, length, velocity, force, l, passive, out)
    }

    /// As [`MappedMuscle::sample_into`] with the passive force given (the engine's own
    /// `mju_muscleBias`, for actuators whose [`MappedMuscle::bias_differs`]).
    ///
    /// # Errors
    /// As [`MappedMuscle::sample_into`].
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn sample_with_passive(
        &self,
        ctrl: f64,
        act: f64,
        length: f64,
        velocity: f64,
        force: f64,
        passive: f64,
        out: &mut MuscleSample,
    ) -> Result<(), BadInput> {
        let l = self.fibre_length(length);
        self.finish(ctrl, act, length, velocity, force, l, passive, out)
    }

    /// The energy model's state alone (no rates) from the actuator's quantities, with
    /// the passive force given or (`None`) worked out here; the flag says whether FISO
    /// or FCE was clamped ([`MuscleSample::clamped`]). For callers that evaluate the
    /// rates of many muscles together ([`metab_energy::EnergyLanes`] over
    /// [`MappedMuscle::energy`]).
    ///
    /// # Errors
    /// As [`MappedMuscle::sample_into`].
    #[inline]
    pub fn state(
        &self,
        ctrl: f64,
        act: f64,
        length: f64,
        velocity: f64,
        force: f64,
        passive: Option<f64>,
    ) -> Result<(MuscleState, bool), BadInput> {
        let l = self.fibre_length(length);
        let passive = passive.unwrap_or_else(|| self.own_passive(length, l));
        self.state_at(ctrl, act, length, velocity, force, l, passive)
    }

    /// As [`MappedMuscle::state`] for a per-step loop over many muscles: the same state
    /// (the same bits) when every input is finite, with `passive_zero` for a given
    /// passive force of 0 (`state(…, Some(0.0))`) and otherwise MuJoCo's worked out
    /// here (`state(…, None)`); `None` when an input is not finite (where `state`
    /// names it), and no clamping flag.
    #[inline(always)]
    pub fn lane_state(
        &self,
        ctrl: f64,
        act: f64,
        length: f64,
        velocity: f64,
        force: f64,
        passive_zero: bool,
    ) -> Option<MuscleState> {
        if !(ctrl + act + length + velocity + force).is_finite() {
            return None;
        }
        let l = self.fibre_length(length);
        let passive = if passive_zero {
            0.0
        } else {
            self.own_passive(length, l)
        };
        let fl = self.curve.force_length(l);
        Some(self.muscle_state(ctrl, act, velocity, l, fl, passive - force, passive))
    }

    /// Normalised fibre length L at an actuator length, as every sample computes it.
    #[inline(always)]
    fn fibre_length(&self, actuator_length: f64) -> f64 {
        self.range0 + (actuator_length - self.lr0) * self.inv_l0
    }

    /// MuJoCo's passive force at an actuator length whose normalised length is `l`:
    /// from the bias parameters where they differ from the gain's, else from the curve.
    #[inline(always)]
    fn own_passive(&self, actuator_length: f64, l: f64) -> f64 {
        if self.bias_differs {
            self.passive_force(actuator_length)
        } else {
            -self.f0 * self.curve.passive(l)
        }
    }

    /// The energy model's state from the inputs, L, FL, the unclamped FCE and MuJoCo's
    /// passive force (≤ 0, actuator force units): FPE is its magnitude, so BHARGAVA04's α
    /// takes active + passive fibre force as OpenSim's probes do ([`MuscleState::fpe`]).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn muscle_state(
        &self,
        ctrl: f64,
        act: f64,
        velocity: f64,
        l: f64,
        fl: f64,
        fce: f64,
        passive: f64,
    ) -> MuscleState {
        MuscleState {
            stim: ctrl.clamp(0.0, 1.0),
            act: act.clamp(0.0, 1.0),
            lce: l * self.l0,
            lce_opt: self.l0,
            vce: velocity,
            fce: fce.max(0.0),
            fiso: fl.clamp(0.0, 1.0),
            fpe: (-passive).max(0.0),
        }
    }

    /// The compiled energy model of this muscle.
    pub fn energy(&self) -> &MuscleEnergy {
        &self.energy
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn state_at(
        &self,
        ctrl: f64,
        act: f64,
        length: f64,
        velocity: f64,
        force: f64,
        l: f64,
        passive: f64,
    ) -> Result<(MuscleState, bool), BadInput> {
        if !(ctrl + act + length + velocity + force).is_finite() {
            for (field, value) in [
                ("ctrl", ctrl),
                ("act", act),
                ("actuator_length", length),
                ("actuator_velocity", velocity),
                ("actuator_force", force),
            ] {
                if !value.is_finite() {
                    return Err(BadInput(field, value));
                }
            }
        }
        let fl = self.curve.force_length(l);
        let fce = passive - force;
        // (A few ULPs below 0 at zero activation is rounding, not a negative FL.)
        let clamped = fl < 0.0 || fce < -1e-9 * self.f0;
        Ok((
            self.muscle_state(ctrl, act, velocity, l, fl, fce, passive),
            clamped,
        ))
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn finish(
        &self,
        ctrl: f64,
        act: f64,
        length: f64,
        velocity: f64,
        force: f64,
        l: f64,
        passive: f64,
        out: &mut MuscleSample,
    ) -> Result<(), BadInput> {
        let (state, clamped) = self.state_at(ctrl, act, length, velocity, force, l, passive)?;
        let rates = self.energy.rates(&state);
        *out = MuscleSample {
            state,
            rates,
            power_w: rates.total * self.mass_kg,
            clamped,
        };
        Ok(())
    }
}

fn from_defaults(f0: f64, l0: f64, d: &Defaults) -> MuscleMass {
    MuscleMass::FromFmax {
        fmax_n: f0,
        lce_opt_m: l0,
        specific_tension_pa: d.specific_tension_pa,
        density_kg_per_m3: d.density_kg_per_m3,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A default `<muscle>` of MuJoCo (range 0.75–1.05, force 200 N, lmin 0.5, lmax 1.6,
    /// vmax 1.5, fpmax 1.3, fvmax 1.2) over a 0.03 m length range.
    fn params() -> ActuatorParams {
        let prm = [0.75, 1.05, 200.0, 1.0, 0.5, 1.6, 1.5, 1.3, 1.2, 0.0];
        ActuatorParams {
            gainprm: prm,
            biasprm: prm,
            lengthrange: [0.1, 0.13],
            acc0: 10.0,
        }
    }

    fn compile(p: &ActuatorParams, version: CurveVersion) -> Result<MappedMuscle, MapError> {
        MappedMuscle::new(
            p,
            Some(&ActuatorEntry {
                ft_percent: 40.0,
                mass: EntryMass::Kg(0.1),
            }),
            &Defaults::default(),
            &EnergyOptions::default(),
            VmaxBasis::MuscleModel,
            version,
        )
    }

    #[test]
    fn geometry_from_gain_parameters() {
        let m = compile(&params(), CurveVersion::Mujoco3).unwrap();
        assert!((m.l0 - 0.1).abs() < 1e-12);
        assert_eq!(m.f0, 200.0);
        assert_eq!(m.vmax_ft, 1.5);
        assert_eq!(m.mass_kg, 0.1);
        // At L = 1 the fibre is at optimum: FL = 1, no passive force.
        let len = m.actuator_length_at(1.0);
        assert!((m.normalised_length(len) - 1.0).abs() < 1e-12);
        assert!((m.force_length(len) - 1.0).abs() < 1e-12);
        assert_eq!(m.passive_force(len), 0.0);
        // scale/acc0 when force < 0.
        let mut p = params();
        p.gainprm[2] = -1.0;
        p.gainprm[3] = 50.0;
        assert_eq!(compile(&p, CurveVersion::Mujoco3).unwrap().f0, 5.0);
    }

    #[test]
    fn samples_active_force_and_clamps() {
        let m = compile(&params(), CurveVersion::Mujoco222).unwrap();
        let len = m.actuator_length_at(1.2);
        let passive = m.passive_force(len);
        assert!(passive < 0.0);
        let active = 0.5 * m.f0 * m.force_length(len);
        let mut s = MuscleSample::default();
        m.sample_into(0.7, 0.5, len, -0.02, passive - active, &mut s)
            .unwrap();
        assert!((s.state.fce - active).abs() < 1e-9);
        assert_eq!((s.state.stim, s.state.act, s.state.vce), (0.7, 0.5, -0.02));
        assert!(!s.clamped);
        let r = s.rates;
        assert_eq!(
            r.total,
            r.activation_heat + r.maintenance_heat + r.sl_heat + r.work_rate
        );
        assert_eq!(s.power_w, r.total * 0.1);
        // The same with the passive force given.
        let mut t = MuscleSample::default();
        m.sample_with_passive(0.7, 0.5, len, -0.02, passive - active, passive, &mut t)
            .unwrap();
        assert_eq!(s, t);
        // The state alone, then the rates: the same.
        let (state, clamped) = m
            .state(0.7, 0.5, len, -0.02, passive - active, None)
            .unwrap();
        assert_eq!((state, clamped), (s.state, s.clamped));
        assert_eq!(m.energy().rates(&state), s.rates);
        assert_eq!(
            m.lane_state(0.7, 0.5, len, -0.02, passive - active, false),
            Some(state)
        );
        let (zero, _) = m
            .state(0.7, 0.5, len, -0.02, passive - active, Some(0.0))
            .unwrap();
        assert_eq!(
            m.lane_state(0.7, 0.5, len, -0.02, passive - active, true),
            Some(zero)
        );
        assert_eq!(m.lane_state(0.7, f64::NAN, len, 0.0, 0.0, false), None);
        // Below lmin 2.2.2's curve is negative: clamped, FISO 0.
        let short = m.actuator_length_at(0.3);
        m.sample_into(0.7, 0.5, short, 0.0, 0.0, &mut s).unwrap();
        assert!(s.clamped && s.state.fiso == 0.0);
        let m3 = compile(&params(), CurveVersion::Mujoco3).unwrap();
        m3.sample_into(0.7, 0.5, short, 0.0, 0.0, &mut s).unwrap();
        assert!(!s.clamped && s.state.fiso == 0.0);
    }

    #[test]
    fn bad_inputs_and_parameters_are_named() {
        let m = compile(&params(), CurveVersion::Mujoco3).unwrap();
        let mut s = MuscleSample::default();
        let e = m
            .sample_into(0.5, 0.5, 0.1, f64::NAN, 0.0, &mut s)
            .unwrap_err();
        assert_eq!(e.0, "actuator_velocity");
        assert_eq!(s, MuscleSample::default());
        let mut p = params();
        p.lengthrange = [0.1, 0.1];
        let e = compile(&p, CurveVersion::Mujoco3).unwrap_err();
        assert!(
            matches!(
                e,
                MapError::Field {
                    field: "lengthrange",
                    ..
                }
            ),
            "{e}"
        );
        let mut p = params();
        p.gainprm[6] = 0.0;
        let e = compile(&p, CurveVersion::Mujoco3).unwrap_err();
        assert!(e.to_string().starts_with("`vmax`"), "{e}");
        let e = MappedMuscle::new(
            &params(),
            Some(&ActuatorEntry {
                ft_percent: 140.0,
                mass: EntryMass::Default,
            }),
            &Defaults::default(),
            &EnergyOptions::default(),
            VmaxBasis::MuscleModel,
            CurveVersion::Mujoco3,
        )
        .unwrap_err();
        assert!(matches!(e, MapError::Energy(_)), "{e}");
    }

    #[test]
    fn differing_bias_uses_the_bias_parameters() {
        let mut p = params();
        p.biasprm[7] = 2.6; // twice fpmax
        let m = compile(&p, CurveVersion::Mujoco3).unwrap();
        assert!(m.bias_differs());
        let len = m.actuator_length_at(1.3);
        let same = compile(&params(), CurveVersion::Mujoco3).unwrap();
        assert!((m.passive_force(len) - 2.0 * same.passive_force(len)).abs() < 1e-9);
        let mut s = MuscleSample::default();
        m.sample_into(0.0, 0.0, len, 0.0, m.passive_force(len), &mut s)
            .unwrap();
        assert!(s.state.fce.abs() < 1e-9);
    }
}
