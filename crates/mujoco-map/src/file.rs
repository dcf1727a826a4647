//! The per-actuator TOML file (`metab mujoco-muscles --muscles`, and the plugin's `muscles`
//! attribute): fibre type and mass of each muscle, energy-model options and the velocity
//! basis. Parsed and checked here; actuator names are checked against a model by the
//! engine adapters.
//!
//! ```toml
//! [energy]                    # optional: metab_energy::EnergyOptions, same field names
//! model = "umb03"             # umb03 | umb10 | uchida16 | bhargava04
//! aerobic_factor = 1.5
//!
//! [adapter]                   # optional
//! vmax_basis = "muscle_model" # or "umb03": see VmaxBasis
//!
//! [defaults]                  # optional: for muscles without an entry
//! ft_percent = 50
//! specific_tension_pa = 250000
//! density_kg_per_m3 = 1059.7
//!
//! [actuators.elbow_flexor]    # one table per MuJoCo <muscle>, by actuator name
//! ft_percent = 40             # required
//! mass_kg = 0.3               # or specific_tension_pa = 300000 (mass from F0 and L0)
//! ```

use std::collections::BTreeMap;

use metab_energy::EnergyOptions;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::muscle::{ActuatorEntry, Defaults, EntryMass, VmaxBasis};

/// `[adapter]` options.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdapterOptions {
    /// The velocity basis. Default [`VmaxBasis::MuscleModel`].
    pub vmax_basis: VmaxBasis,
}

/// What is wrong with a per-actuator file.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum FileError {
    /// It cannot be parsed (unknown keys included), or `[energy]` is invalid.
    #[error("{message}")]
    Config {
        /// What is wrong, with line and column from the TOML parser.
        message: String,
    },
    /// A field of an entry (or of `[defaults]`) is missing or invalid.
    #[error("actuator `{actuator}`: `{field}` {problem}")]
    Field {
        /// Actuator name (`[defaults]` for the defaults table).
        actuator: String,
        /// The field.
        field: &'static str,
        /// What is wrong.
        problem: String,
    },
}

/// The serialised form of an entry (every field optional, so a missing one is reported
/// by name).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEntry {
    ft_percent: Option<f64>,
    mass_kg: Option<f64>,
    specific_tension_pa: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[serde(default)]
    energy: EnergyOptions,
    #[serde(default)]
    adapter: AdapterOptions,
    #[serde(default)]
    defaults: Defaults,
    #[serde(default)]
    actuators: BTreeMap<String, toml::Value>,
}

/// The contents of a per-actuator file, checked.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MuscleTable {
    /// Energy-model options (`[energy]`).
    pub energy: EnergyOptions,
    /// Adapter options (`[adapter]`).
    pub adapter: AdapterOptions,
    /// Defaults (`[defaults]`).
    pub defaults: Defaults,
    /// Entries by actuator name (`[actuators.NAME]`).
    pub actuators: BTreeMap<String, ActuatorEntry>,
}

fn finite_positive(actuator: &str, field: &'static str, v: f64) -> Result<f64, FileError> {
    if !v.is_finite() {
        return Err(FileError::Field {
            actuator: actuator.into(),
            field,
            problem: format!("must be a finite number, got {v}"),
        });
    }
    if v <= 0.0 {
        return Err(FileError::Field {
            actuator: actuator.into(),
            field,
            problem: format!("must be > 0, got {v}"),
        });
    }
    Ok(v)
}

fn percent(actuator: &str, v: f64) -> Result<f64, FileError> {
    if !v.is_finite() || !(0.0..=100.0).contains(&v) {
        return Err(FileError::Field {
            actuator: actuator.into(),
            field: "ft_percent",
            problem: format!("must be 0 to 100 %, got {v}"),
        });
    }
    Ok(v)
}

impl MuscleTable {
    /// Parses and checks TOML text.
    ///
    /// # Errors
    /// [`FileError::Config`] if it cannot be parsed (unknown keys included) or `[energy]`
    /// is invalid, [`FileError::Field`] naming the actuator and field for a missing, NaN
    /// or out-of-range value.
    pub fn from_toml_str(text: &str) -> Result<Self, FileError> {
        let raw: RawFile = toml::from_str(text).map_err(|e| FileError::Config {
            message: e.to_string().trim_end().to_string(),
        })?;
        raw.energy.validate().map_err(|e| FileError::Config {
            message: format!("[energy]: {e}"),
        })?;
        let d = raw.defaults;
        percent("[defaults]", d.ft_percent)?;
        finite_positive("[defaults]", "specific_tension_pa", d.specific_tension_pa)?;
        finite_positive("[defaults]", "density_kg_per_m3", d.density_kg_per_m3)?;
        let mut actuators = BTreeMap::new();
        for (name, value) in raw.actuators {
            let entry: RawEntry =
                value
                    .try_into()
                    .map_err(|e: toml::de::Error| FileError::Config {
                        message: format!("[actuators.{name}]: {}", e.to_string().trim_end()),
                    })?;
            let ft_percent = match entry.ft_percent {
                Some(v) => percent(&name, v)?,
                None => {
                    return Err(FileError::Field {
                        actuator: name,
                        field: "ft_percent",
                        problem: "is missing (every [actuators.NAME] entry sets it)".into(),
                    })
                }
            };
            let mass = match (entry.mass_kg, entry.specific_tension_pa) {
                (Some(m), None) => EntryMass::Kg(finite_positive(&name, "mass_kg", m)?),
                (None, Some(s)) => {
                    EntryMass::SpecificTension(finite_positive(&name, "specific_tension_pa", s)?)
                }
                (None, None) => EntryMass::Default,
                (Some(_), Some(_)) => {
                    return Err(FileError::Field {
                        actuator: name,
                        field: "mass_kg",
                        problem: "and `specific_tension_pa` are both given: give one".into(),
                    })
                }
            };
            actuators.insert(name, ActuatorEntry { ft_percent, mass });
        }
        Ok(MuscleTable {
            energy: raw.energy,
            adapter: raw.adapter,
            defaults: d,
            actuators,
        })
    }
}
