//! Parameters of one muscle: the serialisable description ([`MuscleSpec`]) and the
//! validated form with its derived constants precomputed ([`MuscleParams`]).

use metab_energy::{EnergyParams, MuscleMass};
use serde::{Deserialize, Serialize};

use crate::activation::{rate_constants, time_constants_eq4};
use crate::error::{finite, positive, within, within_open, MuscleError};
use crate::force_velocity::{arel_from_ft, brel_from_arel};
use crate::see::see_stiffness;

/// Maximal CE shortening velocity of the fastest fibres at full activation and LCEOPT,
/// ṼCE(MAX) = 12 LCEOPT/s (UMB03, text after Eq. 2).
pub const VMAX_LCEOPT_PER_S: f64 = 12.0;
/// Half-width of the CE force-length parabola, fraction of LCEOPT (van Soest & Bobbert
/// 1993; reference confidence "memory").
pub const DEFAULT_WIDTH: f64 = 0.56;
/// SEE strain at FMAX (van Soest & Bobbert 1993; reference confidence "memory").
pub const DEFAULT_SEE_STRAIN_AT_FMAX: f64 = 0.04;
/// Minimum (resting) active state ACT_min. UMB03 requires a non-zero resting active state
/// but does not print its value. The authors' own Fortran bounds the active state below
/// by 1e-5 and GaitSym, which embeds that code, by 1e-4 (`shared/reference/
/// van-soest-bobbert-1993.json`); we use 1e-4, which keeps every activation scaling
/// inside the table range of the fast powers (`afactor`, `A^0.6`: ≥ 2^−15). Calibrated:
/// the project spec's first reading was 0.01, at which UMB03's A^0.6 scaling makes a
/// relaxed muscle liberate 4.8–10.2 W/kg at S = 1.5, five to ten times the paper's resting
/// floor of 1 W/kg; at 1e-4 (or 1e-5) a relaxed muscle sits at that floor, as the paper's
/// whole-body accounting (1.2 W/kg for the tissue at rest) assumes.
pub const DEFAULT_ACT_MIN: f64 = 1e-4;
/// Eccentric force asymptote, multiple of FISO (van Soest & Bobbert 1993 `Fasympt`).
pub const DEFAULT_FASYMPT: f64 = 1.5;
/// Ratio of eccentric to concentric slope of the force-velocity curve at V = 0 (van
/// Soest & Bobbert 1993 `slopfac`).
pub const DEFAULT_SLOPFAC: f64 = 2.0;
/// Force, as a fraction of the eccentric asymptote FISO·Fasympt, beyond which the
/// eccentric hyperbola continues as its tangent line. Our choice: van Soest & Bobbert's
/// value (`sloplin`) is not in any source we have (see [`MuscleSpec::ecc_linear_from`]).
pub const DEFAULT_ECC_LINEAR_FROM: f64 = 0.95;
/// Floor on FISO, so the force-velocity relation stays defined outside the
/// force-length range (Umberger's Fortran: `fiso = max(..., 1d-5)`).
pub const DEFAULT_FISO_MIN: f64 = 1e-5;

/// Which source gives the activation and deactivation time constants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeConstantRule {
    /// UMB03 Eq. 4: τACT = 80 − 0.47·%FT ms, τDEACT = 90 − 0.56·%FT ms (the default; the
    /// authors' code uses the same).
    #[default]
    Eq4,
    /// The per-muscle values printed in UMB03 Table I (they do not match Eq. 4 exactly);
    /// needs [`MuscleSpec::table_i`].
    TableI,
}

/// Activation and deactivation time constants of one muscle as printed in UMB03 Table I.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableITimeConstants {
    /// τACT, ms.
    pub t_act_ms: f64,
    /// τDEACT, ms.
    pub t_deact_ms: f64,
}

/// The serialisable description of one muscle. Turn it into [`MuscleParams`] with
/// [`MuscleParams::new`], which validates it.
///
/// Only the first four fields are required in a file; the others default to the
/// constants of this module.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleSpec {
    /// Percentage of fast-twitch fibres %FT, 0–100 (UMB03 Table I).
    pub ft_percent: f64,
    /// Maximal isometric force FMAX, N.
    pub fmax_n: f64,
    /// Optimal CE length LCEOPT, m.
    pub lce_opt_m: f64,
    /// SEE slack length LSLACK, m.
    pub lslack_m: f64,
    /// Half-width of the force-length parabola, fraction of LCEOPT, in (0, 1]. Default
    /// [`DEFAULT_WIDTH`] (0.56).
    #[serde(default = "default_width")]
    pub width: f64,
    /// SEE strain (LSEE − LSLACK)/LSLACK at which F_SEE = FMAX, in (0, 1). Default
    /// [`DEFAULT_SEE_STRAIN_AT_FMAX`] (0.04).
    #[serde(default = "default_see_strain")]
    pub see_strain_at_fmax: f64,
    /// Minimum active state ACT_min, in (0, 1). Default [`DEFAULT_ACT_MIN`] (1e-4).
    #[serde(default = "default_act_min")]
    pub act_min: f64,
    /// ṼCE(MAX) of the fastest fibres, LCEOPT/s, > 0. Default [`VMAX_LCEOPT_PER_S`] (12).
    #[serde(default = "default_vmax")]
    pub vmax_lceopt_per_s: f64,
    /// Eccentric force asymptote, multiple of FISO, > 1. Default [`DEFAULT_FASYMPT`] (1.5).
    #[serde(default = "default_fasympt")]
    pub fasympt: f64,
    /// Eccentric/concentric slope ratio at V = 0, > 0. Default [`DEFAULT_SLOPFAC`] (2).
    #[serde(default = "default_slopfac")]
    pub slopfac: f64,
    /// Fraction of the eccentric asymptote FISO·Fasympt at which the eccentric
    /// hyperbola gives way to its tangent line (value and slope continuous), in
    /// (1/Fasympt, 1). Default [`DEFAULT_ECC_LINEAR_FROM`] (0.95): with Fasympt = 1.5
    /// the line starts at 1.425·FISO, where the hyperbola's slope has fallen to 2.25 %
    /// of its value at V = 0. Our choice (van Soest & Bobbert's `sloplin` is unknown);
    /// it keeps the inverse relation defined for every force and the implicit update
    /// well conditioned.
    #[serde(default = "default_ecc_linear_from")]
    pub ecc_linear_from: f64,
    /// Floor on FISO, in (0, 1). Default [`DEFAULT_FISO_MIN`] (1e-5).
    #[serde(default = "default_fiso_min")]
    pub fiso_min: f64,
    /// Which time constants to use. Default [`TimeConstantRule::Eq4`].
    #[serde(default)]
    pub time_constant_rule: TimeConstantRule,
    /// UMB03 Table I time constants, needed by [`TimeConstantRule::TableI`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table_i: Option<TableITimeConstants>,
    /// Muscle mass, kg, if known directly; `None` derives it from FMAX and LCEOPT (UMB03
    /// Eqs. 5–6, σ = 0.25 MPa, ρ = 1059.7 kg/m³).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
}

fn default_width() -> f64 {
    DEFAULT_WIDTH
}
fn default_see_strain() -> f64 {
    DEFAULT_SEE_STRAIN_AT_FMAX
}
fn default_act_min() -> f64 {
    DEFAULT_ACT_MIN
}
fn default_vmax() -> f64 {
    VMAX_LCEOPT_PER_S
}
fn default_fasympt() -> f64 {
    DEFAULT_FASYMPT
}
fn default_slopfac() -> f64 {
    DEFAULT_SLOPFAC
}
fn default_ecc_linear_from() -> f64 {
    DEFAULT_ECC_LINEAR_FROM
}
fn default_fiso_min() -> f64 {
    DEFAULT_FISO_MIN
}

impl MuscleSpec {
    /// A muscle with the given fibre type and size and every other constant at its default.
    pub fn new(ft_percent: f64, fmax_n: f64, lce_opt_m: f64, lslack_m: f64) -> Self {
        MuscleSpec {
            ft_percent,
            fmax_n,
            lce_opt_m,
            lslack_m,
            width: DEFAULT_WIDTH,
            see_strain_at_fmax: DEFAULT_SEE_STRAIN_AT_FMAX,
            act_min: DEFAULT_ACT_MIN,
            vmax_lceopt_per_s: VMAX_LCEOPT_PER_S,
            fasympt: DEFAULT_FASYMPT,
            slopfac: DEFAULT_SLOPFAC,
            ecc_linear_from: DEFAULT_ECC_LINEAR_FROM,
            fiso_min: DEFAULT_FISO_MIN,
            time_constant_rule: TimeConstantRule::Eq4,
            table_i: None,
            mass_kg: None,
        }
    }
}

/// Validated parameters of one muscle with their derived constants.
///
/// A value of this type is always usable: it can only be built by [`MuscleParams::new`]
/// (or by deserialising a [`MuscleSpec`], which goes through it). Parameters are
/// immutable; the state lives in [`crate::MuscleState`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "MuscleSpec", into = "MuscleSpec")]
pub struct MuscleParams {
    spec: MuscleSpec,
    arel: f64,
    brel: f64,
    k_see: f64,
    t_act_s: f64,
    t_deact_s: f64,
    c1: f64,
    c2: f64,
    inv_lce_opt: f64,
    inv_width: f64,
    ecc: EccentricShape,
    energy: EnergyParams,
}

/// Length- and activation-independent constants of the eccentric branches, so that the
/// implicit update evaluates them with one division (see [`MuscleParams::eccentric_shape`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct EccentricShape {
    /// κ = (Fasympt − 1)·BREL/slopfac, LCEOPT/s: `D = κ·FISO/(FISO + A*)`.
    pub kappa: f64,
    /// Fasympt − 1.
    pub fa1: f64,
    /// ρ = (Fasympt − 1)/((1 − ecc_linear_from)·Fasympt) − 1 > 0: `v_lin = ρ·D`.
    pub rho: f64,
    /// ((1 − ecc_linear_from)·Fasympt)²/((Fasympt − 1)·κ): the linear continuation's
    /// slope is this times `FISO + A*`.
    pub k_per_q: f64,
    /// ecc_linear_from·Fasympt: the linear continuation starts at this times FISO.
    pub lin_fasympt: f64,
}

impl EccentricShape {
    fn new(s: &MuscleSpec, brel: f64) -> Self {
        let fa1 = s.fasympt - 1.0;
        let kappa = fa1 * brel / s.slopfac;
        let mu = (1.0 - s.ecc_linear_from) * s.fasympt;
        EccentricShape {
            kappa,
            fa1,
            rho: fa1 / mu - 1.0,
            k_per_q: mu * mu / (fa1 * kappa),
            lin_fasympt: s.ecc_linear_from * s.fasympt,
        }
    }
}

impl TryFrom<MuscleSpec> for MuscleParams {
    type Error = MuscleError;
    fn try_from(spec: MuscleSpec) -> Result<Self, MuscleError> {
        MuscleParams::new(spec)
    }
}

impl From<MuscleParams> for MuscleSpec {
    fn from(p: MuscleParams) -> Self {
        p.spec
    }
}

impl MuscleParams {
    /// Validates `spec` and precomputes AREL, BREL, kSEE, the time constants and the
    /// activation rate constants c1, c2.
    ///
    /// # Errors
    /// [`MuscleError::NotFinite`] or [`MuscleError::OutOfRange`] naming the first bad
    /// field (ranges are in the field docs of [`MuscleSpec`]);
    /// [`MuscleError::MissingTableI`] if the Table I rule is chosen without Table I values.
    pub fn new(spec: MuscleSpec) -> Result<Self, MuscleError> {
        within("ft_percent", spec.ft_percent, 0.0, 100.0, "0 to 100 %")?;
        positive("fmax_n", spec.fmax_n)?;
        positive("lce_opt_m", spec.lce_opt_m)?;
        positive("lslack_m", spec.lslack_m)?;
        positive("width", spec.width)?;
        within(
            "width",
            spec.width,
            0.0,
            1.0,
            "0 < width <= 1 (fraction of LCEOPT)",
        )?;
        within_open(
            "see_strain_at_fmax",
            spec.see_strain_at_fmax,
            0.0,
            1.0,
            "0 < strain < 1",
        )?;
        within_open("act_min", spec.act_min, 0.0, 1.0, "0 < ACT_min < 1")?;
        positive("vmax_lceopt_per_s", spec.vmax_lceopt_per_s)?;
        finite("fasympt", spec.fasympt)?;
        if spec.fasympt <= 1.0 {
            return Err(MuscleError::OutOfRange {
                field: "fasympt",
                value: spec.fasympt,
                expected: "> 1",
            });
        }
        positive("slopfac", spec.slopfac)?;
        within_open(
            "ecc_linear_from",
            spec.ecc_linear_from,
            1.0 / spec.fasympt,
            1.0,
            "1/fasympt < ecc_linear_from < 1",
        )?;
        within_open("fiso_min", spec.fiso_min, 0.0, 1.0, "0 < fiso_min < 1")?;
        if let Some(t) = spec.table_i {
            positive("table_i.t_act_ms", t.t_act_ms)?;
            positive("table_i.t_deact_ms", t.t_deact_ms)?;
        }
        if let Some(m) = spec.mass_kg {
            positive("mass_kg", m)?;
        }
        let (t_act_s, t_deact_s) = match spec.time_constant_rule {
            TimeConstantRule::Eq4 => time_constants_eq4(spec.ft_percent),
            TimeConstantRule::TableI => {
                let t = spec.table_i.ok_or(MuscleError::MissingTableI)?;
                (t.t_act_ms * 1e-3, t.t_deact_ms * 1e-3)
            }
        };
        let (c1, c2) = rate_constants(t_act_s, t_deact_s);
        let arel = arel_from_ft(spec.ft_percent);
        let mass = match spec.mass_kg {
            Some(kg) => MuscleMass::Kg(kg),
            None => MuscleMass::from_fmax(spec.fmax_n, spec.lce_opt_m),
        };
        let energy = EnergyParams::new(spec.ft_percent, mass)?;
        let brel = brel_from_arel(arel, spec.vmax_lceopt_per_s);
        Ok(MuscleParams {
            spec,
            arel,
            brel,
            k_see: see_stiffness(spec.fmax_n, spec.see_strain_at_fmax, spec.lslack_m),
            t_act_s,
            t_deact_s,
            c1,
            c2,
            inv_lce_opt: 1.0 / spec.lce_opt_m,
            inv_width: 1.0 / spec.width,
            ecc: EccentricShape::new(&spec, brel),
            energy,
        })
    }

    /// The same muscle with another time-constant rule.
    ///
    /// # Errors
    /// [`MuscleError::MissingTableI`] if `rule` is Table I and the muscle has no Table I values.
    pub fn with_time_constant_rule(&self, rule: TimeConstantRule) -> Result<Self, MuscleError> {
        MuscleParams::new(MuscleSpec {
            time_constant_rule: rule,
            ..self.spec
        })
    }

    /// The description this was built from.
    #[inline]
    pub fn spec(&self) -> &MuscleSpec {
        &self.spec
    }
    /// %FT, 0–100.
    #[inline]
    pub fn ft_percent(&self) -> f64 {
        self.spec.ft_percent
    }
    /// FMAX, N.
    #[inline]
    pub fn fmax(&self) -> f64 {
        self.spec.fmax_n
    }
    /// LCEOPT, m.
    #[inline]
    pub fn lce_opt(&self) -> f64 {
        self.spec.lce_opt_m
    }
    /// LSLACK, m.
    #[inline]
    pub fn lslack(&self) -> f64 {
        self.spec.lslack_m
    }
    /// Force-length half-width, fraction of LCEOPT.
    #[inline]
    pub fn width(&self) -> f64 {
        self.spec.width
    }
    /// ACT_min.
    #[inline]
    pub fn act_min(&self) -> f64 {
        self.spec.act_min
    }
    /// AREL = 0.1 + 0.4·%FT/100 (UMB03 Eq. 1), in FMAX.
    #[inline]
    pub fn arel(&self) -> f64 {
        self.arel
    }
    /// BREL = AREL·ṼCE(MAX) (UMB03 Eq. 2), LCEOPT/s.
    #[inline]
    pub fn brel(&self) -> f64 {
        self.brel
    }
    /// SEE stiffness kSEE = FMAX/(strain·LSLACK)², N/m².
    #[inline]
    pub fn k_see(&self) -> f64 {
        self.k_see
    }
    /// Activation time constant τACT, s.
    #[inline]
    pub fn t_act(&self) -> f64 {
        self.t_act_s
    }
    /// Deactivation time constant τDEACT, s.
    #[inline]
    pub fn t_deact(&self) -> f64 {
        self.t_deact_s
    }
    /// Activation rate constant c1 = 1/τACT − c2 (UMB03 Eq. 3), 1/s.
    #[inline]
    pub fn c1(&self) -> f64 {
        self.c1
    }
    /// Activation rate constant c2 = 1/τDEACT (UMB03 Eq. 3), 1/s.
    #[inline]
    pub fn c2(&self) -> f64 {
        self.c2
    }
    /// 1/LCEOPT, 1/m.
    #[inline]
    pub fn inv_lce_opt(&self) -> f64 {
        self.inv_lce_opt
    }
    /// 1/width.
    #[inline]
    pub fn inv_width(&self) -> f64 {
        self.inv_width
    }
    /// Constants of the eccentric branches (implicit update).
    #[inline]
    pub(crate) fn eccentric_shape(&self) -> &EccentricShape {
        &self.ecc
    }
    /// FISO and dFISO/dLCE (1/m) at CE length `lce` (m): the force-length parabola
    /// ([`crate::force_length::fiso_and_slope_at_length`]) of this muscle.
    #[inline]
    pub fn fiso_at(&self, lce: f64) -> (f64, f64) {
        crate::force_length::fiso_and_slope_at_length(
            lce,
            self.inv_lce_opt,
            self.inv_width,
            self.spec.fiso_min,
        )
    }
    /// The energy-model parameters of this muscle (%FT and mass), for
    /// [`metab_energy::rates`].
    #[inline]
    pub fn energy_params(&self) -> EnergyParams {
        self.energy
    }
    /// Muscle mass, kg: [`MuscleSpec::mass_kg`] if given, else `FMAX/σ·ρ·LCEOPT` with
    /// σ = 0.25 MPa, ρ = 1059.7 kg/m³ (UMB03 Eqs. 5–6).
    #[inline]
    pub fn mass_kg(&self) -> f64 {
        self.energy.mass_kg()
    }
}
