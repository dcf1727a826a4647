//! The per-actuator TOML file: fibre type and mass of each muscle, energy-model options and
//! the velocity basis.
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
use std::path::Path;

use metab_energy::EnergyOptions;
pub use metab_mujoco_map::{ActuatorEntry, Defaults, EntryMass, VmaxBasis};
use serde::{Deserialize, Serialize};

use crate::error::AdapterError;

/// `[adapter]` options.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdapterOptions {
    /// The velocity basis. Default [`VmaxBasis::MuscleModel`].
    pub vmax_basis: VmaxBasis,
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

/// The per-actuator settings: from a TOML file, or all defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleFile {
    /// Where it came from (file name), or `None` for [`MuscleFile::defaults`].
    pub origin: Option<String>,
    /// Energy-model options (`[energy]`).
    pub energy: EnergyOptions,
    /// Adapter options (`[adapter]`).
    pub adapter: AdapterOptions,
    /// Defaults (`[defaults]`).
    pub defaults: Defaults,
    /// Entries by actuator name (`[actuators.NAME]`).
    pub actuators: BTreeMap<String, ActuatorEntry>,
}

fn finite_positive(actuator: &str, field: &'static str, v: f64) -> Result<f64, AdapterError> {
    if !v.is_finite() {
        return Err(AdapterError::Field {
            actuator: actuator.into(),
            field,
            problem: format!("must be a finite number, got {v}"),
        });
    }
    if v <= 0.0 {
        return Err(AdapterError::Field {
            actuator: actuator.into(),
            field,
            problem: format!("must be > 0, got {v}"),
        });
    }
    Ok(v)
}

fn percent(actuator: &str, v: f64) -> Result<f64, AdapterError> {
    if !v.is_finite() || !(0.0..=100.0).contains(&v) {
        return Err(AdapterError::Field {
            actuator: actuator.into(),
            field: "ft_percent",
            problem: format!("must be 0 to 100 %, got {v}"),
        });
    }
    Ok(v)
}

impl MuscleFile {
    /// No file: defaults for every muscle, default energy options and basis.
    pub fn defaults() -> Self {
        MuscleFile {
            origin: None,
            energy: EnergyOptions::default(),
            adapter: AdapterOptions::default(),
            defaults: Defaults::default(),
            actuators: BTreeMap::new(),
        }
    }

    /// Reads and checks a TOML file.
    ///
    /// # Errors
    /// [`AdapterError::Config`] if it cannot be read or parsed (unknown keys included),
    /// [`AdapterError::Field`] naming the actuator and field for a missing, NaN or
    /// out-of-range value. Actuator names are checked against a model by
    /// [`crate::MuscleSet::new`].
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, AdapterError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| AdapterError::Config {
            origin: origin.clone(),
            message: format!("cannot read: {e}"),
        })?;
        Self::from_toml_str(&text, &origin)
    }

    /// Parses and checks TOML text; `origin` names it in errors.
    ///
    /// # Errors
    /// As [`MuscleFile::from_path`].
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, AdapterError> {
        let raw: RawFile = toml::from_str(text).map_err(|e| AdapterError::Config {
            origin: origin.into(),
            message: e.to_string().trim_end().to_string(),
        })?;
        raw.energy.validate().map_err(|e| AdapterError::Config {
            origin: origin.into(),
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
                    .map_err(|e: toml::de::Error| AdapterError::Config {
                        origin: origin.into(),
                        message: format!("[actuators.{name}]: {}", e.to_string().trim_end()),
                    })?;
            let ft_percent = match entry.ft_percent {
                Some(v) => percent(&name, v)?,
                None => {
                    return Err(AdapterError::Field {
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
                    return Err(AdapterError::Field {
                        actuator: name,
                        field: "mass_kg",
                        problem: "and `specific_tension_pa` are both given: give one".into(),
                    })
                }
            };
            actuators.insert(name, ActuatorEntry { ft_percent, mass });
        }
        Ok(MuscleFile {
            origin: Some(origin.into()),
            energy: raw.energy,
            adapter: raw.adapter,
            defaults: d,
            actuators,
        })
    }
}
