//! All the MuJoCo muscles of a model, and the per-step meter that integrates their energy.

use std::fmt;

use mujoco22::{Data, Model, ObjKind};
use serde::Serialize;

use crate::config::MuscleFile;
use crate::error::AdapterError;
use crate::muscle::{kinds_text, Hot, MuscleActuator, MuscleSample};
use metab_mujoco_map::BadInput;

/// The `<muscle>` actuators of a model, compiled for the energy model.
#[derive(Debug, Clone)]
pub struct MuscleSet {
    muscles: Vec<MuscleActuator>,
    hot: Vec<Hot>,
    other_actuators: Vec<String>,
    warnings: Vec<String>,
    file: MuscleFile,
}

impl MuscleSet {
    /// Compiles every `<muscle>` of `model` with the settings of `file`.
    ///
    /// Muscles without an entry get `[defaults]` (50 % FT, mass from σ = 0.25 MPa unless
    /// the file says otherwise) and a warning ([`MuscleSet::warnings`]); so does every
    /// muscle when `file` is [`MuscleFile::defaults`]. Other actuators are left out
    /// ([`MuscleSet::other_actuators`]).
    ///
    /// # Errors
    /// [`AdapterError::UnknownActuator`] for an entry naming no actuator,
    /// [`AdapterError::NotAMuscle`] for an entry naming an actuator that is not a
    /// `<muscle>`, [`AdapterError::NoMuscles`], and [`AdapterError::Field`] /
    /// [`AdapterError::Energy`] naming the actuator for parameters MuJoCo or the energy
    /// model cannot use.
    pub fn new(model: &Model, file: &MuscleFile) -> Result<Self, AdapterError> {
        let origin = file.origin.clone().unwrap_or_else(|| "<defaults>".into());
        let names: Vec<String> = (0..model.nu())
            .map(|id| {
                model
                    .name(ObjKind::Actuator, id)
                    .map_or_else(|| format!("#{id}"), str::to_owned)
            })
            .collect();
        for name in file.actuators.keys() {
            let Some(id) = names.iter().position(|n| n == name) else {
                return Err(AdapterError::UnknownActuator {
                    origin,
                    name: name.clone(),
                    known: names.join(", "),
                });
            };
            if !model.actuator_kinds(id)?.is_muscle() {
                return Err(AdapterError::NotAMuscle {
                    name: name.clone(),
                    kinds: kinds_text(model, id),
                    hint: "the per-actuator file has an entry for it",
                });
            }
        }
        let mut muscles = Vec::new();
        let mut other_actuators = Vec::new();
        let mut defaulted = Vec::new();
        for (id, name) in names.iter().enumerate() {
            if !model.actuator_kinds(id)?.is_muscle() {
                other_actuators.push(name.clone());
                continue;
            }
            let entry = file.actuators.get(name);
            if entry.is_none() {
                defaulted.push(name.clone());
            }
            muscles.push(MuscleActuator::new(
                model,
                id,
                entry,
                &file.defaults,
                &file.energy,
                file.adapter.vmax_basis,
            )?);
        }
        if muscles.is_empty() {
            return Err(AdapterError::NoMuscles);
        }
        let mut warnings = Vec::new();
        if !defaulted.is_empty() {
            let d = &file.defaults;
            let why = match &file.origin {
                None => "no per-actuator file was given".to_string(),
                Some(o) => format!("{o} has no entry for them"),
            };
            warnings.push(format!(
                "{why}: {} muscle(s) use the defaults ({} % FT, mass from σ = {} MPa and \
                 ρ = {} kg/m³ with F0 and L0 from the model): {}",
                defaulted.len(),
                d.ft_percent,
                d.specific_tension_pa / 1e6,
                d.density_kg_per_m3,
                defaulted.join(", ")
            ));
        }
        Ok(MuscleSet {
            hot: muscles.iter().map(|m| m.hot.clone()).collect(),
            muscles,
            other_actuators,
            warnings,
            file: file.clone(),
        })
    }

    /// The compiled muscles, in actuator order.
    pub fn muscles(&self) -> &[MuscleActuator] {
        &self.muscles
    }

    /// Names of the model's actuators that are not `<muscle>`s (not evaluated).
    pub fn other_actuators(&self) -> &[String] {
        &self.other_actuators
    }

    /// Warnings from compiling (muscles on defaults).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The settings used.
    pub fn file(&self) -> &MuscleFile {
        &self.file
    }

    /// Every muscle's sample from `data` as it stands, into `out` (resized); returns the
    /// total metabolic power, W.
    ///
    /// All inputs must be of one instant: call it after [`Data::forward`]. (After
    /// [`Data::step`], `act` is already the next step's while the actuator lengths,
    /// velocities and forces are still this step's: use [`EnergyMeter::step`].)
    ///
    /// # Errors
    /// [`AdapterError::NotFinite`] naming the actuator and quantity.
    pub fn evaluate(&self, data: &Data, out: &mut Vec<MuscleSample>) -> Result<f64, AdapterError> {
        self.evaluate_with(data, data.act(), out)
    }

    fn evaluate_with(
        &self,
        data: &Data,
        act: &[f64],
        out: &mut Vec<MuscleSample>,
    ) -> Result<f64, AdapterError> {
        self.evaluate_accumulate(data, act, out, None)
    }

    /// One pass over the muscles: samples into `out` and, with `totals`, the energy of a
    /// step of `dt` seconds added to them.
    fn evaluate_accumulate(
        &self,
        data: &Data,
        act: &[f64],
        out: &mut Vec<MuscleSample>,
        mut totals: Option<(&mut [MuscleTotals], f64)>,
    ) -> Result<f64, AdapterError> {
        out.resize(self.muscles.len(), MuscleSample::default());
        let (ctrl, length, velocity, force) = (
            data.ctrl(),
            data.actuator_length(),
            data.actuator_velocity(),
            data.actuator_force(),
        );
        let time = data.time();
        let mut total = 0.0;
        for (k, (m, slot)) in self.hot.iter().zip(out.iter_mut()).enumerate() {
            let id = m.id;
            m.sample_into(
                ctrl[id],
                act[m.act_index],
                length[id],
                velocity[id],
                force[id],
                slot,
            )
            .map_err(|BadInput(field, value)| AdapterError::NotFinite {
                actuator: self.muscles[k].name.clone(),
                field,
                value,
                time,
            })?;
            total += slot.power_w;
            if let Some((totals, dt)) = totals.as_mut() {
                let tot = &mut totals[k];
                let w = m.mass_kg * *dt;
                let r = &slot.rates;
                tot.activation_j += r.activation_heat * w;
                tot.maintenance_j += r.maintenance_heat * w;
                tot.sl_j += r.sl_heat * w;
                tot.work_j += r.work_rate * w;
                tot.total_j += slot.power_w * *dt;
                tot.clamped_steps += u64::from(slot.clamped);
            }
        }
        Ok(total)
    }
}

/// Energy of one muscle over a run, J.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct MuscleTotals {
    /// Actuator name.
    pub name: String,
    /// Fast-twitch fibres, %.
    pub ft_percent: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Whether fibre type and mass are defaults.
    pub defaulted: bool,
    /// Activation heat, J.
    pub activation_j: f64,
    /// Maintenance heat, J.
    pub maintenance_j: f64,
    /// Shortening/lengthening heat, J.
    pub sl_j: f64,
    /// CE work, J.
    pub work_j: f64,
    /// Total metabolic energy, J.
    pub total_j: f64,
    /// Steps at which MuJoCo 2.2.2's negative force-length curve was clamped.
    pub clamped_steps: u64,
}

/// The energy summary of a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Summary {
    /// Energy model name.
    pub model: String,
    /// Velocity basis.
    pub vmax_basis: String,
    /// Simulated duration, s.
    pub duration_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Per muscle.
    pub muscles: Vec<MuscleTotals>,
    /// Sum over muscles, J.
    pub total_j: f64,
    /// Mean metabolic power of all muscles, W.
    pub mean_power_w: f64,
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "energy model {} (vmax basis {}), {:.3} s, {} steps",
            self.model, self.vmax_basis, self.duration_s, self.steps
        )?;
        writeln!(
            f,
            "{:<24} {:>5} {:>8} {:>10} {:>10} {:>10} {:>10} {:>10} {:>9}",
            "muscle",
            "%FT",
            "mass kg",
            "act J",
            "maint J",
            "sh/len J",
            "work J",
            "total J",
            "mean W"
        )?;
        let d = self.duration_s.max(f64::MIN_POSITIVE);
        for m in &self.muscles {
            writeln!(
                f,
                "{:<24} {:>5.1} {:>8.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>9.3}{}",
                m.name,
                m.ft_percent,
                m.mass_kg,
                m.activation_j,
                m.maintenance_j,
                m.sl_j,
                m.work_j,
                m.total_j,
                m.total_j / d,
                if m.defaulted { "  (defaults)" } else { "" }
            )?;
        }
        write!(
            f,
            "{:<24} {:>5} {:>8.4} {:>54.4} {:>9.3}",
            "all muscles",
            "",
            self.muscles.iter().map(|m| m.mass_kg).sum::<f64>(),
            self.total_j,
            self.mean_power_w
        )
    }
}

/// Steps a simulation and integrates every muscle's energy (rate × time step, the rate at
/// the start of each step, as MuJoCo's forces are).
#[derive(Debug, Clone)]
pub struct EnergyMeter {
    set: MuscleSet,
    act: Vec<f64>,
    samples: Vec<MuscleSample>,
    totals: Vec<MuscleTotals>,
    duration_s: f64,
    steps: u64,
    power_w: f64,
}

impl EnergyMeter {
    /// A meter over `set`, all totals zero.
    pub fn new(set: MuscleSet) -> Self {
        let totals = set
            .muscles()
            .iter()
            .map(|m| MuscleTotals {
                name: m.name.clone(),
                ft_percent: m.ft_percent,
                mass_kg: m.mass_kg,
                defaulted: m.defaulted,
                ..Default::default()
            })
            .collect();
        EnergyMeter {
            act: Vec::new(),
            samples: Vec::with_capacity(set.muscles().len()),
            totals,
            set,
            duration_s: 0.0,
            steps: 0,
            power_w: 0.0,
        }
    }

    /// The muscles.
    pub fn set(&self) -> &MuscleSet {
        &self.set
    }

    /// One [`Data::step`], then every muscle's energy rate at the step's start: the
    /// actuator lengths, velocities and forces MuJoCo computed for the step, with the
    /// activation it used (kept from before the step) and the controls. Returns the total
    /// metabolic power, W.
    ///
    /// # Errors
    /// MuJoCo's error from the step, or [`AdapterError::NotFinite`] naming the actuator.
    pub fn step(&mut self, data: &mut Data) -> Result<f64, AdapterError> {
        let t0 = data.time();
        self.act.clear();
        self.act.extend_from_slice(data.act());
        data.step()?;
        let dt = data.time() - t0;
        let power = self.set.evaluate_accumulate(
            data,
            &self.act,
            &mut self.samples,
            Some((&mut self.totals, dt)),
        )?;
        self.duration_s += dt;
        self.steps += 1;
        self.power_w = power;
        Ok(power)
    }

    /// The samples of the last [`EnergyMeter::step`], one per muscle.
    pub fn samples(&self) -> &[MuscleSample] {
        &self.samples
    }

    /// Total metabolic power at the last step, W.
    pub fn power_w(&self) -> f64 {
        self.power_w
    }

    /// The energy summary so far.
    pub fn summary(&self) -> Summary {
        let total_j = self.totals.iter().map(|m| m.total_j).sum();
        let file = self.set.file();
        Summary {
            model: file.energy.model.name().into(),
            vmax_basis: match file.adapter.vmax_basis {
                crate::VmaxBasis::MuscleModel => "muscle_model".into(),
                crate::VmaxBasis::Umb03 => "umb03".into(),
            },
            duration_s: self.duration_s,
            steps: self.steps,
            muscles: self.totals.clone(),
            total_j,
            mean_power_w: if self.duration_s > 0.0 {
                total_j / self.duration_s
            } else {
                0.0
            },
        }
    }
}
