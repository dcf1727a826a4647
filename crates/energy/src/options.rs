//! Model options: the paper's working conditions and every ambiguity it leaves, each a
//! named choice with the spec's default.

use serde::{Deserialize, Serialize};

use crate::error::{finite, magnitude, within, EnergyError};
use crate::limits;

/// Where the resting-rate floor on heat applies (UMB03: "the total heat rate is not
/// allowed to fall below 1.0 W/kg when muscle active state is very low").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeatFloor {
    /// The paper's text: the total heat `ḣAM + ḣSL`, after scaling by S, is at least the
    /// floor. Any top-up is booked to activation and maintenance heat in their 40:60 (or
    /// length-scaled) proportion. Default.
    #[default]
    TotalHeatAfterS,
    /// The authors' own code: `ḣAM` is floored before it is multiplied by S.
    ActivationMaintenanceBeforeS,
    /// No floor (for comparisons only).
    None,
}

/// How the slow-twitch shortening heat is capped at speeds above ṼMAX_ST.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlowTwitchCap {
    /// Cap `−αS_ST·Ṽ` at `αS_ST·ṼMAX_ST` (100 W/kg) before weighting by `(1 − FT)`.
    /// The only reading that reproduces the paper's Fig. 1. Default.
    #[default]
    BeforeWeighting,
    /// Cap the weighted term `−αS_ST·Ṽ·(1 − FT)` at 100 W/kg (a literal reading of the
    /// sentence after Eq. 18; does not reproduce Fig. 1).
    AfterWeighting,
    /// No cap (does not reproduce Fig. 1).
    None,
}

/// Which energy-rate model to evaluate. All take the same [`crate::MuscleState`] and
/// return the same [`crate::EnergyRates`] breakdown; UMB03 is the default.
///
/// Serialised as a name (`"umb03"`, `"umb10"`, `"uchida16"`, `"bhargava04"`), or for
/// BHARGAVA04 with its option as `{"bhargava04": {"shortening": "force_dependent"}}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(from = "ModelRepr", into = "ModelRepr")]
pub enum EnergyModel {
    /// Umberger, Gerritsen & Martin (2003), the project's model ([`crate::heat`]). Default.
    #[default]
    Umb03,
    /// Umberger (2010): UMB03 with `αL = 0.3·αS_ST` and CE work counted only while
    /// shortening ([`crate::umb10`]).
    Umb10,
    /// OpenSim's `Umberger2010MuscleMetabolicsProbe` at its defaults (Uchida et al. 2016):
    /// UMB03 with excitation-dependent fibre recruitment and no negative muscle power
    /// ([`crate::uchida16`]).
    Uchida16,
    /// Bhargava, Pandy & Anderson (2004) ([`crate::bhargava04`]).
    Bhargava04 {
        /// The shortening-heat coefficient α. Default [`Bhargava04Shortening::Constant`].
        shortening: Bhargava04Shortening,
    },
}

/// BHARGAVA04's shortening-heat coefficient α (in `Ṡ = −α·V`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Bhargava04Shortening {
    /// `α = 0.25·FCE` while shortening, 0 while lengthening. Default.
    #[default]
    Constant,
    /// `α = 0.16·FISO·FMAX·ACT + 0.18·FCE` while shortening, `0.157·FCE` while lengthening.
    /// Needs FMAX ([`crate::EnergyParams::fmax_n`]) and FISO at every length.
    ForceDependent,
}

impl EnergyModel {
    /// BHARGAVA04 with its default (constant) shortening coefficient.
    pub const BHARGAVA04: EnergyModel = EnergyModel::Bhargava04 {
        shortening: Bhargava04Shortening::Constant,
    };

    /// The model's short name: `umb03`, `umb10`, `uchida16` or `bhargava04`.
    pub fn name(&self) -> &'static str {
        match self {
            EnergyModel::Umb03 => "umb03",
            EnergyModel::Umb10 => "umb10",
            EnergyModel::Uchida16 => "uchida16",
            EnergyModel::Bhargava04 { .. } => "bhargava04",
        }
    }
}

impl std::str::FromStr for EnergyModel {
    type Err = EnergyError;

    /// Parses a model name (as [`EnergyModel::name`], case-insensitive); `bhargava04` gives
    /// the constant shortening coefficient.
    fn from_str(s: &str) -> Result<Self, EnergyError> {
        match s.to_ascii_lowercase().as_str() {
            "umb03" => Ok(EnergyModel::Umb03),
            "umb10" => Ok(EnergyModel::Umb10),
            "uchida16" => Ok(EnergyModel::Uchida16),
            "bhargava04" => Ok(EnergyModel::BHARGAVA04),
            _ => Err(EnergyError::UnknownName {
                field: "model",
                value: s.to_owned(),
                expected: "umb03, umb10, uchida16 or bhargava04",
            }),
        }
    }
}

/// Names of the models as serialised.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ModelName {
    Umb03,
    Umb10,
    Uchida16,
    Bhargava04,
}

/// BHARGAVA04's fields as serialised.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct Bhargava04Fields {
    shortening: Bhargava04Shortening,
}

/// The serialised form of [`EnergyModel`].
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(untagged)]
enum ModelRepr {
    Name(ModelName),
    Bhargava04 { bhargava04: Bhargava04Fields },
}

impl From<ModelRepr> for EnergyModel {
    fn from(r: ModelRepr) -> Self {
        match r {
            ModelRepr::Name(ModelName::Umb03) => EnergyModel::Umb03,
            ModelRepr::Name(ModelName::Umb10) => EnergyModel::Umb10,
            ModelRepr::Name(ModelName::Uchida16) => EnergyModel::Uchida16,
            ModelRepr::Name(ModelName::Bhargava04) => EnergyModel::BHARGAVA04,
            ModelRepr::Bhargava04 { bhargava04 } => EnergyModel::Bhargava04 {
                shortening: bhargava04.shortening,
            },
        }
    }
}

impl From<EnergyModel> for ModelRepr {
    fn from(m: EnergyModel) -> Self {
        match m {
            EnergyModel::Umb03 => ModelRepr::Name(ModelName::Umb03),
            EnergyModel::Umb10 => ModelRepr::Name(ModelName::Umb10),
            EnergyModel::Uchida16 => ModelRepr::Name(ModelName::Uchida16),
            EnergyModel::Bhargava04 {
                shortening: Bhargava04Shortening::Constant,
            } => ModelRepr::Name(ModelName::Bhargava04),
            EnergyModel::Bhargava04 { shortening } => ModelRepr::Bhargava04 {
                bhargava04: Bhargava04Fields { shortening },
            },
        }
    }
}

/// The C¹ smooth form of a model (for gradient-based optimisers): every switch of the
/// exact model becomes a `0.5 + 0.5·tanh(b·x)` blend or a soft maximum
/// `(x + sqrt(x² + ε²))/2` (see [`crate::smooth`]). As `b → ∞` and `ε → 0` the smooth form
/// converges to the exact one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Smoothing {
    /// Sharpness b of the tanh blends, per unit of the switched quantity (STIM − ACT and
    /// LCE/LCEOPT − 1, both dimensionless). Must be > 0.
    pub b: f64,
    /// Width ε of the soft maxima, in the unit of the quantity switched: LCEOPT/s for the
    /// velocity sign and the slow-twitch cap, W/kg for the heat floor and the
    /// negative-power clamp, LCE/LCEOPT for BHARGAVA04's length curve. Default `1/b`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epsilon: Option<f64>,
}

impl Smoothing {
    /// Smoothing with sharpness `b` and soft-max width `ε = 1/b`.
    pub fn new(b: f64) -> Self {
        Smoothing { b, epsilon: None }
    }

    /// The soft-max width ε (`1/b` unless given).
    pub fn epsilon(&self) -> f64 {
        self.epsilon.unwrap_or(1.0 / self.b)
    }

    /// Checks `b` and ε are finite and > 0.
    ///
    /// # Errors
    /// [`EnergyError`] naming `smoothing.b` or `smoothing.epsilon`.
    pub fn validate(&self) -> Result<(), EnergyError> {
        magnitude("smoothing.b", self.b, limits::SMOOTHING_B, "1e-3 to 1e12")?;
        magnitude(
            "smoothing.epsilon",
            self.epsilon(),
            limits::SMOOTHING_EPSILON,
            "1e-12 to 1e3",
        )?;
        Ok(())
    }
}

/// Options of the energy models. `Default` gives the spec's choices (UMB03, exact).
///
/// The readings of UMB03's ambiguities (`heat_floor`, `slow_twitch_cap`) apply to every
/// model that has the term; their defaults give each variant as `energy-variants.md`
/// states it. BHARGAVA04 has no aerobic factor: `aerobic_factor` does not enter it.
///
/// | field | default | effect |
/// |---|---|---|
/// | `model` | [`EnergyModel::Umb03`] | which model |
/// | `smoothing` | `None` (exact) | the model's C¹ smooth form |
/// | `aerobic_factor` | 1.5 | S: 1.0 mainly anaerobic, 1.5 mainly aerobic; multiplies all heat |
/// | `heat_floor` | [`HeatFloor::TotalHeatAfterS`] | where the resting floor applies |
/// | `heat_floor_w_per_kg` | 1.0 | the resting heat rate, W/kg |
/// | `slow_twitch_cap` | [`SlowTwitchCap::BeforeWeighting`] | ST shortening-heat cap |
/// | `vmax_ft` | 12 | ṼMAX of fast-twitch fibres, LCEOPT/s (= BREL/AREL) |
/// | `ft_st_vmax_ratio` | 2.5 | ṼMAX_FT / ṼMAX_ST |
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnergyOptions {
    /// Aerobic scaling factor S (UMB03: 1.0 anaerobic, 1.5 aerobic). Default 1.5.
    pub aerobic_factor: f64,
    /// Where the resting heat floor applies. Default [`HeatFloor::TotalHeatAfterS`].
    pub heat_floor: HeatFloor,
    /// Resting heat rate used as the floor, W/kg. Default 1.0.
    pub heat_floor_w_per_kg: f64,
    /// Slow-twitch shortening heat cap reading. Default [`SlowTwitchCap::BeforeWeighting`].
    pub slow_twitch_cap: SlowTwitchCap,
    /// Maximal shortening speed of fast-twitch fibres ṼMAX_FT, LCEOPT/s. Default 12.
    pub vmax_ft: f64,
    /// Ratio ṼMAX_FT / ṼMAX_ST. Default 2.5.
    pub ft_st_vmax_ratio: f64,
    /// The energy model. Default [`EnergyModel::Umb03`].
    pub model: EnergyModel,
    /// `Some` for the model's smooth form, `None` (default) for the exact one.
    pub smoothing: Option<Smoothing>,
}

impl Default for EnergyOptions {
    fn default() -> Self {
        EnergyOptions {
            aerobic_factor: 1.5,
            heat_floor: HeatFloor::TotalHeatAfterS,
            heat_floor_w_per_kg: 1.0,
            slow_twitch_cap: SlowTwitchCap::BeforeWeighting,
            vmax_ft: 12.0,
            ft_st_vmax_ratio: 2.5,
            model: EnergyModel::Umb03,
            smoothing: None,
        }
    }
}

impl EnergyOptions {
    /// The defaults with S = 1.0 (mainly anaerobic conditions).
    pub fn anaerobic() -> Self {
        EnergyOptions {
            aerobic_factor: 1.0,
            ..Self::default()
        }
    }

    /// The defaults with S = 1.5 (mainly aerobic conditions; the default).
    pub fn aerobic() -> Self {
        Self::default()
    }

    /// Returns the options with the model replaced.
    #[must_use]
    pub fn with_model(self, model: EnergyModel) -> Self {
        EnergyOptions { model, ..self }
    }

    /// Returns the options with the smooth form of sharpness `b` (ε = 1/b).
    #[must_use]
    pub fn with_smoothing(self, b: f64) -> Self {
        EnergyOptions {
            smoothing: Some(Smoothing::new(b)),
            ..self
        }
    }

    /// Returns the options with the aerobic factor S replaced.
    #[must_use]
    pub fn with_aerobic_factor(self, aerobic_factor: f64) -> Self {
        EnergyOptions {
            aerobic_factor,
            ..self
        }
    }

    /// Checks every field is finite and in its range of [`crate::limits`]: S in
    /// `[0.1, 10]`, the floor in `[0, 1000]` W/kg, ṼMAX_FT in `[0.1, 1000]`, the ratio in
    /// `[0.1, 100]`, the smoothing's b in `[1e-3, 1e12]` and ε in `[1e-12, 1e3]`.
    ///
    /// # Errors
    /// [`EnergyError`] naming the first bad field.
    pub fn validate(&self) -> Result<(), EnergyError> {
        magnitude(
            "aerobic_factor",
            self.aerobic_factor,
            limits::AEROBIC_FACTOR,
            "0.1 to 10 (the paper's are 1.0 and 1.5)",
        )?;
        finite("heat_floor_w_per_kg", self.heat_floor_w_per_kg)?;
        if self.heat_floor_w_per_kg < 0.0 {
            return Err(EnergyError::OutOfRange {
                field: "heat_floor_w_per_kg",
                value: self.heat_floor_w_per_kg,
                expected: ">= 0",
            });
        }
        within(
            "heat_floor_w_per_kg",
            self.heat_floor_w_per_kg,
            0.0,
            limits::HEAT_FLOOR_W_PER_KG_MAX,
            "0 to 1000 W/kg",
        )?;
        magnitude(
            "vmax_ft",
            self.vmax_ft,
            limits::VMAX_FT,
            "0.1 to 1000 LCEOPT/s",
        )?;
        magnitude(
            "ft_st_vmax_ratio",
            self.ft_st_vmax_ratio,
            limits::FT_ST_VMAX_RATIO,
            "0.1 to 100",
        )?;
        if let Some(smoothing) = &self.smoothing {
            smoothing.validate()?;
        }
        Ok(())
    }

    /// ṼMAX_ST = ṼMAX_FT / 2.5, LCEOPT/s.
    pub fn vmax_st(&self) -> f64 {
        self.vmax_ft / self.ft_st_vmax_ratio
    }
}
