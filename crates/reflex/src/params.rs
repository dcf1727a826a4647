//! The controller file: every gain, offset and threshold of the reflex controller, and
//! the initial state it starts from, as plain serde data (`metab walk reflex simulate
//! --controller FILE`). Parameters are shared between the legs.
//!
//! Notation (Geyer & Herr 2010): F = muscle force / FMAX, l = LCE / LCEOPT, pitch = the
//! trunk's forward lean from vertical (rad; gait2d's trunk angle is positive backward, so
//! pitch = −q_trunk), knee flexion = −q_knee (rad; gait2d's knee is negative in flexion),
//! leg load = the foot's vertical ground force / body weight, foot ahead = the foot's
//! mid-point (heel and toe) forward of the hip joint, m.

use std::path::Path;

use serde::{Deserialize, Serialize};

use metab_gait::names::NQ;

use crate::error::ReflexError;

/// The value of [`ReflexController::format`].
pub const FORMAT: &str = "metab-reflex-controller/1";

/// Neural transmission delays, s (Geyer & Herr 2010: 5 ms hip, 10 ms knee, 20 ms ankle).
/// Every sensor a muscle's reflex reads arrives this late ([`crate::delay`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NeuralDelays {
    /// Iliopsoas, glutei, hamstrings, rectus femoris and the trunk sensors they read, s.
    pub hip_s: f64,
    /// Vasti and the knee and contralateral-load sensors they read, s.
    pub knee_s: f64,
    /// Soleus, gastrocnemius, tibialis anterior, s.
    pub ankle_s: f64,
}

/// The gait state machine of each leg ([`crate::phase`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateMachine {
    /// Leg load above which a leg is in stance, body weights (SCONE: 0.1–0.2).
    pub stance_load_threshold_bw: f64,
    /// Early stance becomes late stance when the foot is less than this far ahead of the
    /// hip, m (0: when the foot passes under the hip).
    pub late_stance_foot_ahead_m: f64,
    /// Swing becomes landing when the foot is more than this far ahead of the hip, m.
    pub landing_foot_ahead_m: f64,
}

/// Trunk balance in stance: a PD law on the trunk's pitch, shared by the hip muscles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrunkBalance {
    /// Reference forward lean θ_ref, rad (Geyer & Herr: 0.105, 6°).
    pub pitch_ref_rad: f64,
}

/// Soleus (ankle delay).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Soleus {
    /// Positive force feedback in stance, G_SOL (Geyer & Herr: 1.2).
    pub force_gain: f64,
}

/// Tibialis anterior (ankle delay).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TibialisAnterior {
    /// Length feedback in every state, G_TA (Geyer & Herr: 1.1).
    pub length_gain: f64,
    /// Length offset l_off,TA, LCE/LCEOPT (Geyer & Herr: 0.71).
    pub length_offset: f64,
    /// Inhibition by the soleus force in stance, G_SOL,TA (Geyer & Herr: 0.3).
    pub soleus_force_gain: f64,
}

/// Gastrocnemius (ankle delay).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gastrocnemius {
    /// Positive force feedback in stance, G_GAS (Geyer & Herr: 1.1).
    pub force_gain: f64,
}

/// Vasti (knee delay).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vasti {
    /// Constant stimulation in landing and stance, S0,VAS (Geyer & Herr: 0.09).
    pub stance_stim: f64,
    /// Positive force feedback in landing and stance, G_VAS (Geyer & Herr: 1.15).
    pub force_gain: f64,
    /// Knee flexion below which an extending knee inhibits the vasti, φ_off, rad
    /// (Geyer & Herr: about 10° of flexion).
    pub knee_flexion_offset_rad: f64,
    /// Gain of that inhibition, k_φ, per rad (Geyer & Herr: 2).
    pub knee_gain: f64,
    /// Inhibition by the other leg's load in lift-off (double support), per body weight.
    pub contralateral_load_gain: f64,
}

/// A hip muscle's trunk-balance law in stance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StanceBalance {
    /// Constant stimulation in stance (Geyer & Herr: 0.05).
    pub stance_stim: f64,
    /// Proportional gain on the pitch error, k_p, per rad (Geyer & Herr: 1.91).
    pub pitch_gain: f64,
    /// Derivative gain on the pitch rate, k_d, per rad/s (Geyer & Herr: 0.25).
    pub pitch_rate_gain: f64,
}

/// Hamstrings (hip delay).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hamstrings {
    /// Trunk balance in stance (extends the hip when the trunk pitches forward).
    pub stance: StanceBalance,
    /// Positive force feedback in swing and landing, G_HAM (Geyer & Herr: 0.65): the
    /// late-swing brake of the knee and hip.
    pub swing_force_gain: f64,
}

/// Glutei (hip delay).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Glutei {
    /// Trunk balance in stance (extends the hip when the trunk pitches forward).
    pub stance: StanceBalance,
    /// Positive force feedback in swing and landing, G_GLU (Geyer & Herr: 0.4).
    pub swing_force_gain: f64,
}

/// Iliopsoas (hip delay).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Iliopsoas {
    /// Trunk balance in stance (flexes the hip when the trunk pitches backward).
    pub stance: StanceBalance,
    /// Length feedback in swing and landing, G_HFL (Geyer & Herr: 0.35).
    pub swing_length_gain: f64,
    /// Its length offset l_off,HFL, LCE/LCEOPT (Geyer & Herr: 0.60).
    pub swing_length_offset: f64,
    /// Inhibition by the stretched hamstrings in swing, G_HAM,HFL (Geyer & Herr: 4).
    pub hamstring_length_gain: f64,
    /// Its hamstring length offset l_off,HAM, LCE/LCEOPT (Geyer & Herr: 0.85).
    pub hamstring_length_offset: f64,
    /// Swing hip flexion with the trunk's lean, k_lean, per rad (Geyer & Herr: 1.15).
    pub trunk_lean_gain: f64,
}

/// Rectus femoris (hip delay): a length reflex in lift-off and swing (see the crate docs
/// for why this role).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RectusFemoris {
    /// Length feedback in lift-off and swing, per LCEOPT.
    pub length_gain: f64,
    /// Its length offset, LCE/LCEOPT.
    pub length_offset: f64,
}

/// Swing initiation in double support (Geyer & Herr 2010): the trailing leg in lift-off
/// gets this much more hip flexor and this much less glutei stimulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwingInitiation {
    /// ΔS (Geyer & Herr: 0.25).
    pub stim_change: f64,
}

/// The body state the controller starts from (a walking state: the shipped open-loop
/// step's initial state and small offsets around it). Muscle states start at the
/// isometric equilibrium with ACT = [`ReflexController::pre_stim`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialPose {
    /// Generalised positions (`metab_gait::names::JOINTS` order), m and rad.
    pub qpos: [f64; NQ],
    /// Generalised velocities, m/s and rad/s.
    pub qvel: [f64; NQ],
}

/// A reflex controller: its laws' gains and offsets, state machine, delays and initial
/// state (see the module docs for the notation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReflexController {
    /// [`FORMAT`].
    pub format: String,
    /// Free-form notes (where the controller came from).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
    /// The repository body model it was made for (a file name of `models/`, e.g.
    /// `gait2d-re99.xml`); absent = `models/gait2d.xml`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// The named muscle set it was made for (`shipped`, `calibrated`); absent = shipped.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub muscles: Option<String>,
    /// Pre-stimulation S0 of every muscle in every state (Geyer & Herr: 0.01).
    pub pre_stim: f64,
    /// Neural delays.
    pub delays: NeuralDelays,
    /// The gait state machine.
    pub state_machine: StateMachine,
    /// Trunk balance reference.
    pub trunk: TrunkBalance,
    /// Soleus laws.
    pub soleus: Soleus,
    /// Tibialis anterior laws.
    pub tibialis_anterior: TibialisAnterior,
    /// Gastrocnemius laws.
    pub gastrocnemius: Gastrocnemius,
    /// Vasti laws.
    pub vasti: Vasti,
    /// Hamstrings laws.
    pub hamstrings: Hamstrings,
    /// Glutei laws.
    pub glutei: Glutei,
    /// Iliopsoas laws.
    pub iliopsoas: Iliopsoas,
    /// Rectus femoris laws.
    pub rectus_femoris: RectusFemoris,
    /// Swing initiation in double support.
    pub swing_initiation: SwingInitiation,
    /// Initial state.
    pub initial: InitialPose,
}

/// Geyer & Herr (2010)'s published gains (their Table 1 as the spec restates it), with
/// the given initial state: the optimiser's starting point.
pub fn geyer_herr_2010(initial: InitialPose) -> ReflexController {
    let balance = StanceBalance {
        stance_stim: 0.05,
        pitch_gain: 1.91,
        pitch_rate_gain: 0.25,
    };
    ReflexController {
        format: FORMAT.into(),
        notes: None,
        model: None,
        muscles: None,
        pre_stim: 0.01,
        delays: NeuralDelays {
            hip_s: 0.005,
            knee_s: 0.010,
            ankle_s: 0.020,
        },
        state_machine: StateMachine {
            stance_load_threshold_bw: 0.15,
            late_stance_foot_ahead_m: 0.0,
            landing_foot_ahead_m: 0.1,
        },
        trunk: TrunkBalance {
            pitch_ref_rad: 0.105,
        },
        soleus: Soleus { force_gain: 1.2 },
        tibialis_anterior: TibialisAnterior {
            length_gain: 1.1,
            length_offset: 0.71,
            soleus_force_gain: 0.3,
        },
        gastrocnemius: Gastrocnemius { force_gain: 1.1 },
        vasti: Vasti {
            stance_stim: 0.09,
            force_gain: 1.15,
            knee_flexion_offset_rad: 10f64.to_radians(),
            knee_gain: 2.0,
            contralateral_load_gain: 0.5,
        },
        hamstrings: Hamstrings {
            stance: balance,
            swing_force_gain: 0.65,
        },
        glutei: Glutei {
            stance: balance,
            swing_force_gain: 0.4,
        },
        iliopsoas: Iliopsoas {
            stance: balance,
            swing_length_gain: 0.35,
            swing_length_offset: 0.60,
            hamstring_length_gain: 4.0,
            hamstring_length_offset: 0.85,
            trunk_lean_gain: 1.15,
        },
        rectus_femoris: RectusFemoris {
            length_gain: 0.35,
            length_offset: 0.9,
        },
        swing_initiation: SwingInitiation { stim_change: 0.25 },
        initial,
    }
}

/// How a field may range: `(JSON path, lower, upper)`, bounds inclusive.
type Range = (&'static str, f64, f64);

impl ReflexController {
    /// Reads a controller file and validates it.
    ///
    /// # Errors
    /// [`ReflexError::Io`], [`ReflexError::Json`] (a missing or unknown field is named; a
    /// syntax error, e.g. a `NaN`, which JSON does not have, quotes its line), or
    /// [`ReflexError::Invalid`] from [`Self::validate`].
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, ReflexError> {
        let p = path.as_ref();
        let text = std::fs::read_to_string(p).map_err(|source| ReflexError::Io {
            path: p.display().to_string(),
            source,
        })?;
        Self::from_json(&text).map_err(|e| match e {
            ReflexError::Json { message, .. } => ReflexError::Json {
                path: p.display().to_string(),
                message,
            },
            other => other,
        })
    }

    /// Parses and validates controller JSON.
    ///
    /// # Errors
    /// As [`Self::from_path`] (with `path` `"<json>"`).
    pub fn from_json(text: &str) -> Result<Self, ReflexError> {
        let c: ReflexController = serde_json::from_str(text).map_err(|e| {
            let line = text.lines().nth(e.line().saturating_sub(1)).unwrap_or("");
            let message = if e.is_syntax() || e.is_eof() {
                format!("{e}: `{}`", line.trim())
            } else {
                e.to_string()
            };
            ReflexError::Json {
                path: "<json>".into(),
                message,
            }
        })?;
        c.validate()?;
        Ok(c)
    }

    /// Writes the controller as pretty JSON.
    ///
    /// # Errors
    /// [`ReflexError::Io`].
    pub fn write(&self, path: impl AsRef<Path>) -> Result<(), ReflexError> {
        let p = path.as_ref();
        let text = serde_json::to_string_pretty(self).expect("a controller serialises");
        std::fs::write(p, text + "\n").map_err(|source| ReflexError::Io {
            path: p.display().to_string(),
            source,
        })
    }

    /// Every scalar field as `(JSON path, lower, upper, value)`, bounds inclusive, in a
    /// fixed order: what [`Self::validate`] checks and what an optimiser may vary.
    pub fn fields(&self) -> Vec<(&'static str, f64, f64, f64)> {
        self.scalars()
            .into_iter()
            .map(|((path, lo, hi), v)| (path, lo, hi, v))
            .collect()
    }

    /// Sets a number by its JSON path: a scalar field of [`Self::fields`] (e.g.
    /// `vasti.knee_gain`) or an element of the initial state (`initial.qpos[3]`). The value
    /// is not validated here ([`Self::validate`] does that).
    ///
    /// # Errors
    /// [`ReflexError::Invalid`] for a path that names no number.
    pub fn set(&mut self, path: &str, value: f64) -> Result<(), ReflexError> {
        let unknown = || ReflexError::invalid(path, "names no number of the controller");
        if path.starts_with("initial.") {
            *self.initial_mut(path).ok_or_else(unknown)? = value;
            return Ok(());
        }
        let mut v = serde_json::to_value(&*self).map_err(|_| unknown())?;
        let mut node = &mut v;
        for key in path.split('.') {
            node = node.get_mut(key).ok_or_else(unknown)?;
        }
        if !node.is_number() {
            return Err(unknown());
        }
        *node = serde_json::Value::from(value);
        *self = serde_json::from_value(v).map_err(|_| unknown())?;
        Ok(())
    }

    /// The element of the initial state a path `initial.qpos[k]` / `initial.qvel[k]`
    /// names.
    fn initial_mut(&mut self, path: &str) -> Option<&mut f64> {
        let (name, index) = path.strip_prefix("initial.")?.split_once('[')?;
        let k: usize = index.strip_suffix(']')?.parse().ok().filter(|&k| k < NQ)?;
        match name {
            "qpos" => Some(&mut self.initial.qpos[k]),
            "qvel" => Some(&mut self.initial.qvel[k]),
            _ => None,
        }
    }

    /// The number at a JSON path (as [`Self::set`]).
    ///
    /// # Errors
    /// [`ReflexError::Invalid`] for a path that names no number.
    pub fn get(&self, path: &str) -> Result<f64, ReflexError> {
        let unknown = || ReflexError::invalid(path, "names no number of the controller");
        if path.starts_with("initial.") {
            return self
                .clone()
                .initial_mut(path)
                .map(|v| *v)
                .ok_or_else(unknown);
        }
        self.fields()
            .into_iter()
            .find(|f| f.0 == path)
            .map(|f| f.3)
            .ok_or_else(unknown)
    }

    /// The scalar fields with their allowed ranges, in a fixed order.
    fn scalars(&self) -> Vec<(Range, f64)> {
        let c = self;
        let (ham, glu, hfl) = (c.hamstrings.stance, c.glutei.stance, c.iliopsoas.stance);
        vec![
            (("pre_stim", 0.0, 1.0), c.pre_stim),
            (("delays.hip_s", 0.0, 0.1), c.delays.hip_s),
            (("delays.knee_s", 0.0, 0.1), c.delays.knee_s),
            (("delays.ankle_s", 0.0, 0.1), c.delays.ankle_s),
            (
                ("state_machine.stance_load_threshold_bw", 0.01, 1.0),
                c.state_machine.stance_load_threshold_bw,
            ),
            (
                ("state_machine.late_stance_foot_ahead_m", -0.5, 0.5),
                c.state_machine.late_stance_foot_ahead_m,
            ),
            (
                ("state_machine.landing_foot_ahead_m", -0.5, 0.8),
                c.state_machine.landing_foot_ahead_m,
            ),
            (("trunk.pitch_ref_rad", -0.5, 0.5), c.trunk.pitch_ref_rad),
            (("soleus.force_gain", 0.0, 10.0), c.soleus.force_gain),
            (
                ("tibialis_anterior.length_gain", 0.0, 20.0),
                c.tibialis_anterior.length_gain,
            ),
            (
                ("tibialis_anterior.length_offset", 0.0, 2.0),
                c.tibialis_anterior.length_offset,
            ),
            (
                ("tibialis_anterior.soleus_force_gain", 0.0, 10.0),
                c.tibialis_anterior.soleus_force_gain,
            ),
            (
                ("gastrocnemius.force_gain", 0.0, 10.0),
                c.gastrocnemius.force_gain,
            ),
            (("vasti.stance_stim", 0.0, 1.0), c.vasti.stance_stim),
            (("vasti.force_gain", 0.0, 10.0), c.vasti.force_gain),
            (
                ("vasti.knee_flexion_offset_rad", -0.5, 1.5),
                c.vasti.knee_flexion_offset_rad,
            ),
            (("vasti.knee_gain", 0.0, 20.0), c.vasti.knee_gain),
            (
                ("vasti.contralateral_load_gain", 0.0, 10.0),
                c.vasti.contralateral_load_gain,
            ),
            (("hamstrings.stance.stance_stim", 0.0, 1.0), ham.stance_stim),
            (("hamstrings.stance.pitch_gain", 0.0, 20.0), ham.pitch_gain),
            (
                ("hamstrings.stance.pitch_rate_gain", 0.0, 10.0),
                ham.pitch_rate_gain,
            ),
            (
                ("hamstrings.swing_force_gain", 0.0, 10.0),
                c.hamstrings.swing_force_gain,
            ),
            (("glutei.stance.stance_stim", 0.0, 1.0), glu.stance_stim),
            (("glutei.stance.pitch_gain", 0.0, 20.0), glu.pitch_gain),
            (
                ("glutei.stance.pitch_rate_gain", 0.0, 10.0),
                glu.pitch_rate_gain,
            ),
            (
                ("glutei.swing_force_gain", 0.0, 10.0),
                c.glutei.swing_force_gain,
            ),
            (("iliopsoas.stance.stance_stim", 0.0, 1.0), hfl.stance_stim),
            (("iliopsoas.stance.pitch_gain", 0.0, 20.0), hfl.pitch_gain),
            (
                ("iliopsoas.stance.pitch_rate_gain", 0.0, 10.0),
                hfl.pitch_rate_gain,
            ),
            (
                ("iliopsoas.swing_length_gain", 0.0, 20.0),
                c.iliopsoas.swing_length_gain,
            ),
            (
                ("iliopsoas.swing_length_offset", 0.0, 2.0),
                c.iliopsoas.swing_length_offset,
            ),
            (
                ("iliopsoas.hamstring_length_gain", 0.0, 20.0),
                c.iliopsoas.hamstring_length_gain,
            ),
            (
                ("iliopsoas.hamstring_length_offset", 0.0, 2.0),
                c.iliopsoas.hamstring_length_offset,
            ),
            (
                ("iliopsoas.trunk_lean_gain", -10.0, 10.0),
                c.iliopsoas.trunk_lean_gain,
            ),
            (
                ("rectus_femoris.length_gain", 0.0, 20.0),
                c.rectus_femoris.length_gain,
            ),
            (
                ("rectus_femoris.length_offset", 0.0, 2.0),
                c.rectus_femoris.length_offset,
            ),
            (
                ("swing_initiation.stim_change", 0.0, 1.0),
                c.swing_initiation.stim_change,
            ),
        ]
    }

    /// Checks that the format is [`FORMAT`], every number is finite and inside its range
    /// (gains and delays non-negative, stimulations and thresholds in 0–1), and the
    /// initial state finite with its hip above the ground.
    ///
    /// # Errors
    /// [`ReflexError::Invalid`] naming the first bad field by its JSON path.
    pub fn validate(&self) -> Result<(), ReflexError> {
        if self.format != FORMAT {
            return Err(ReflexError::invalid(
                "format",
                format!("is {:?}, expected {FORMAT:?}", self.format),
            ));
        }
        for ((name, lo, hi), v) in self.scalars() {
            if !v.is_finite() {
                return Err(ReflexError::invalid(name, format!("{v} is not finite")));
            }
            if !(lo..=hi).contains(&v) {
                return Err(ReflexError::invalid(
                    name,
                    format!("{v} is outside {lo} … {hi}"),
                ));
            }
        }
        for (name, q) in [
            ("initial.qpos", &self.initial.qpos),
            ("initial.qvel", &self.initial.qvel),
        ] {
            if let Some(k) = q.iter().position(|x| !x.is_finite()) {
                return Err(ReflexError::invalid(
                    format!("{name}[{k}]"),
                    format!("{} is not finite", q[k]),
                ));
            }
        }
        if self.initial.qpos[metab_gait::names::Q_ROOT_Z] <= 0.3 {
            return Err(ReflexError::invalid(
                "initial.qpos[1]",
                "the hip must start above 0.3 m (the model standing has it at 0.95 m)",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> ReflexController {
        let mut q = [0.0; NQ];
        q[1] = 0.92;
        geyer_herr_2010(InitialPose {
            qpos: q,
            qvel: [0.0; NQ],
        })
    }

    #[test]
    fn geyer_herrs_gains_are_valid_and_round_trip_through_json() {
        let c = example();
        c.validate().unwrap();
        let text = serde_json::to_string_pretty(&c).unwrap();
        assert_eq!(ReflexController::from_json(&text).unwrap(), c);
    }

    #[test]
    fn a_negative_delay_is_refused_by_name() {
        let mut c = example();
        c.delays.knee_s = -0.01;
        let e = c.validate().unwrap_err().to_string();
        assert!(e.starts_with("delays.knee_s:"), "{e}");
    }

    #[test]
    fn a_nan_gain_is_refused_by_name() {
        let mut c = example();
        c.soleus.force_gain = f64::NAN;
        let e = c.validate().unwrap_err().to_string();
        assert!(
            e.starts_with("soleus.force_gain:") && e.contains("not finite"),
            "{e}"
        );
        // in a file, JSON has no NaN: the parse error quotes the line with the field
        let text = serde_json::to_string_pretty(&example())
            .unwrap()
            .replace("\"force_gain\": 1.2", "\"force_gain\": NaN");
        let e = ReflexController::from_json(&text).unwrap_err().to_string();
        assert!(e.contains("\"force_gain\": NaN"), "{e}");
    }

    #[test]
    fn numbers_are_set_and_read_by_their_json_paths() {
        let mut c = example();
        c.set("vasti.knee_gain", 3.5).unwrap();
        c.set("hamstrings.stance.pitch_gain", 2.5).unwrap();
        c.set("initial.qpos[4]", -0.2).unwrap();
        assert_eq!(c.vasti.knee_gain, 3.5);
        assert_eq!(c.hamstrings.stance.pitch_gain, 2.5);
        assert_eq!(c.initial.qpos[4], -0.2);
        assert_eq!(c.get("vasti.knee_gain").unwrap(), 3.5);
        assert_eq!(c.get("initial.qpos[4]").unwrap(), -0.2);
        for bad in [
            "vasti",
            "vasti.nothing",
            "initial.qpos[9]",
            "initial.act[0]",
            "format",
        ] {
            let e = c.clone().set(bad, 1.0).unwrap_err().to_string();
            assert!(e.starts_with(bad), "{bad}: {e}");
        }
    }

    #[test]
    fn a_missing_or_unknown_field_is_named() {
        let text = serde_json::to_string_pretty(&example()).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let mut missing = v.clone();
        missing["vasti"]
            .as_object_mut()
            .unwrap()
            .remove("knee_gain");
        let e = ReflexController::from_json(&missing.to_string())
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing field `knee_gain`"), "{e}");
        let mut unknown = v;
        unknown["soleus"]["length_gain"] = 1.0.into();
        let e = ReflexController::from_json(&unknown.to_string())
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `length_gain`"), "{e}");
    }
}
