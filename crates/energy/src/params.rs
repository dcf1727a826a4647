//! Per-muscle parameters of the energy model: fibre type and mass.

use serde::{Deserialize, Serialize};

use crate::error::{magnitude, within, EnergyError};
use crate::limits;

/// Specific tension σ used for muscle masses unless told otherwise, Pa (UMB03: 0.25 MPa).
pub const SPECIFIC_TENSION_PA: f64 = 0.25e6;
/// Density ρ of mammalian muscle, kg/m³ (UMB03, after Mendez & Keys 1960).
pub const MUSCLE_DENSITY_KG_PER_M3: f64 = 1059.7;

/// Muscle mass from maximal isometric force: `PCSA = FMAX/σ` (UMB03 Eq. 5) and
/// `m = PCSA·ρ·LCEOPT` (UMB03 Eq. 6).
///
/// `fmax_n` in N, `lce_opt_m` in m, `specific_tension_pa` in Pa, `density_kg_per_m3` in
/// kg/m³; returns kg. No validation: see [`MuscleMass::resolve`].
#[inline]
pub fn muscle_mass_kg(
    fmax_n: f64,
    lce_opt_m: f64,
    specific_tension_pa: f64,
    density_kg_per_m3: f64,
) -> f64 {
    let pcsa_m2 = fmax_n / specific_tension_pa;
    pcsa_m2 * density_kg_per_m3 * lce_opt_m
}

/// [`limits::MASS_KG`] in words.
const MASS_RANGE: &str = "1e-9 kg to 1e4 kg";
/// [`limits::FMAX_N`] in words.
const FMAX_RANGE: &str = "1e-6 N to 1e8 N";

/// How a muscle's mass is known: given directly (other models and tools do), or derived
/// from FMAX and LCEOPT through σ and ρ (UMB03 Eqs. 5–6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MuscleMass {
    /// The mass in kg.
    Kg(f64),
    /// Derived from maximal isometric force and optimal fibre length.
    FromFmax {
        /// Maximal isometric force FMAX, N.
        fmax_n: f64,
        /// Optimal CE length LCEOPT, m.
        lce_opt_m: f64,
        /// Specific tension σ, Pa (default 0.25 MPa).
        #[serde(default = "default_sigma")]
        specific_tension_pa: f64,
        /// Muscle density ρ, kg/m³ (default 1059.7).
        #[serde(default = "default_rho")]
        density_kg_per_m3: f64,
    },
}

fn default_sigma() -> f64 {
    SPECIFIC_TENSION_PA
}
fn default_rho() -> f64 {
    MUSCLE_DENSITY_KG_PER_M3
}

impl MuscleMass {
    /// Mass from FMAX and LCEOPT with the paper's σ = 0.25 MPa and ρ = 1059.7 kg/m³.
    pub fn from_fmax(fmax_n: f64, lce_opt_m: f64) -> Self {
        MuscleMass::FromFmax {
            fmax_n,
            lce_opt_m,
            specific_tension_pa: SPECIFIC_TENSION_PA,
            density_kg_per_m3: MUSCLE_DENSITY_KG_PER_M3,
        }
    }

    /// The mass in kg, after checking every input is finite and positive.
    ///
    /// # Errors
    /// [`EnergyError`] naming the first non-finite or non-positive input.
    pub fn resolve(&self) -> Result<f64, EnergyError> {
        match *self {
            MuscleMass::Kg(m) => magnitude("mass_kg", m, limits::MASS_KG, MASS_RANGE),
            MuscleMass::FromFmax {
                fmax_n,
                lce_opt_m,
                specific_tension_pa,
                density_kg_per_m3,
            } => {
                let m = muscle_mass_kg(
                    magnitude("fmax_n", fmax_n, limits::FMAX_N, FMAX_RANGE)?,
                    magnitude("lce_opt_m", lce_opt_m, limits::LCE_OPT_M, "1e-6 m to 10 m")?,
                    magnitude(
                        "specific_tension_pa",
                        specific_tension_pa,
                        limits::MATERIAL,
                        "1 to 1e9 Pa",
                    )?,
                    magnitude(
                        "density_kg_per_m3",
                        density_kg_per_m3,
                        limits::MATERIAL,
                        "1 to 1e9 kg/m³",
                    )?,
                );
                // the mass these give, named as such (FMAX and LCEOPT are each in range)
                magnitude("mass_kg (from fmax_n)", m, limits::MASS_KG, MASS_RANGE)
            }
        }
    }
}

/// Validated energy parameters of one muscle: fibre-type composition, mass and
/// (optionally) maximal isometric force.
///
/// Built by [`EnergyParams::new`] (or deserialised, which validates the same way), so a
/// value of this type is always usable: `%FT` in `[0, 100]`, mass finite and > 0, FMAX
/// (when known) finite and > 0.
///
/// FMAX is needed only by BHARGAVA04 with
/// [`Bhargava04Shortening::ForceDependent`](crate::Bhargava04Shortening::ForceDependent)
/// (its `0.16·FISO·FMAX·ACT` term). It is known when the mass was derived from it
/// ([`MuscleMass::FromFmax`]) or given with [`EnergyParams::with_fmax_n`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawEnergyParams", into = "RawEnergyParams")]
pub struct EnergyParams {
    ft_percent: f64,
    mass_kg: f64,
    fmax_n: Option<f64>,
}

/// The serialised form of [`EnergyParams`].
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEnergyParams {
    ft_percent: f64,
    mass_kg: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fmax_n: Option<f64>,
}

impl TryFrom<RawEnergyParams> for EnergyParams {
    type Error = EnergyError;
    fn try_from(raw: RawEnergyParams) -> Result<Self, EnergyError> {
        let p = EnergyParams::new(raw.ft_percent, MuscleMass::Kg(raw.mass_kg))?;
        match raw.fmax_n {
            Some(f) => p.with_fmax_n(f),
            None => Ok(p),
        }
    }
}

impl From<EnergyParams> for RawEnergyParams {
    fn from(p: EnergyParams) -> Self {
        RawEnergyParams {
            ft_percent: p.ft_percent,
            mass_kg: p.mass_kg,
            fmax_n: p.fmax_n,
        }
    }
}

impl EnergyParams {
    /// Parameters of a muscle with `ft_percent` % fast-twitch fibres (0–100) and the given mass.
    ///
    /// # Errors
    /// [`EnergyError::OutOfRange`] for `%FT` outside `[0, 100]` or a mass ≤ 0,
    /// [`EnergyError::NotFinite`] for NaN or infinite inputs.
    pub fn new(ft_percent: f64, mass: MuscleMass) -> Result<Self, EnergyError> {
        let ft_percent = within("ft_percent", ft_percent, 0.0, 100.0, "0 to 100 %")?;
        let mass_kg = mass.resolve()?;
        let fmax_n = match mass {
            MuscleMass::FromFmax { fmax_n, .. } => Some(fmax_n),
            MuscleMass::Kg(_) => None,
        };
        Ok(EnergyParams {
            ft_percent,
            mass_kg,
            fmax_n,
        })
    }

    /// The parameters with maximal isometric force FMAX (N) given.
    ///
    /// # Errors
    /// [`EnergyError`] naming `fmax_n` if it is not finite and > 0.
    pub fn with_fmax_n(self, fmax_n: f64) -> Result<Self, EnergyError> {
        Ok(EnergyParams {
            fmax_n: Some(magnitude("fmax_n", fmax_n, limits::FMAX_N, FMAX_RANGE)?),
            ..self
        })
    }

    /// Maximal isometric force FMAX, N, if known.
    pub fn fmax_n(&self) -> Option<f64> {
        self.fmax_n
    }

    /// Percentage of fast-twitch fibres, %.
    pub fn ft_percent(&self) -> f64 {
        self.ft_percent
    }

    /// Fast-twitch fraction FT = %FT/100.
    pub fn ft_fraction(&self) -> f64 {
        self.ft_percent / 100.0
    }

    /// Muscle mass, kg.
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }
}
