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
pub use metab_mujoco_map::{ActuatorEntry, AdapterOptions, Defaults, EntryMass, VmaxBasis};
use metab_mujoco_map::{FileError, MuscleTable};

use crate::error::AdapterError;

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
        let table = MuscleTable::from_toml_str(text).map_err(|e| match e {
            FileError::Field {
                actuator,
                field,
                problem,
            } => AdapterError::Field {
                actuator,
                field,
                problem,
            },
            other => AdapterError::Config {
                origin: origin.into(),
                message: other.to_string(),
            },
        })?;
        Ok(MuscleFile {
            origin: Some(origin.into()),
            energy: table.energy,
            adapter: table.adapter,
            defaults: table.defaults,
            actuators: table.actuators,
        })
    }
}
