//! One plugin instance compiled for a model, and its per-step evaluation (pure Rust on
//! slices of `mjData`'s arrays).

use metab_energy::{EnergyLanes, LaneRates, LaneStates, MuscleState};
use metab_mujoco_map::{
    ActuatorEntry, ActuatorParams, CurveVersion, Defaults, EntryMass, MapError, MappedMuscle,
    MuscleSample,
};

/// Muscles whose energy rates are evaluated together ([`EnergyLanes`]).
pub(crate) const LANES: usize = 8;

use crate::config::{Config, ConfigError};

/// What the plugin reads of one actuator in `mjModel`.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorView {
    /// Name (`#id` when unnamed).
    pub name: String,
    /// Muscle dynamics and muscle gain.
    pub muscle: bool,
    /// The bias: `Some(true)` muscle bias, `Some(false)` no bias, `None` another bias
    /// (not measured).
    pub muscle_bias: Option<bool>,
    /// Index of its (last) activation in `mjData.act`, if it has one.
    pub act_adr: Option<usize>,
    /// Index of its (first) control in `mjData.ctrl` (`actuator_ctrladr`).
    pub ctrl_adr: usize,
    /// Index of its (first) force output in `actuator_length/velocity/force`
    /// (`actuator_outadr`).
    pub out_adr: usize,
    /// Its gain, bias and geometry.
    pub params: ActuatorParams,
}

/// How a muscle's passive force is known.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Passive {
    /// MuJoCo's muscle bias (worked out by the mapping).
    Muscle,
    /// No bias: `actuator_force` is all active.
    None,
}

/// Where a measured muscle's inputs are in `mjData` (its mapping is in
/// `Instance::maps`).
#[derive(Debug, Clone)]
struct Muscle {
    id: usize,
    act_adr: usize,
    ctrl_adr: usize,
    out_adr: usize,
    passive: Passive,
}

/// What every step reads of a measured muscle after its rates: 16 bytes, so that the
/// muscles of a model stay in a few cache lines.
#[derive(Debug, Clone, Copy)]
struct Output {
    /// The mapping's `mass_kg`.
    mass_kg: f64,
    /// Its actuator id (`1 + id` is its power's index in the output).
    id: u32,
}

/// The layout of the sensor's output, `1 + nu + 4·terms + energy` values: whole-body power
/// (W), each actuator's power (W, by actuator id; 0 for actuators not measured; MuJoCo
/// asks for the sensor's size before it has compiled the actuators, so the size cannot
/// depend on which are muscles), optionally the four terms
/// (activation, maintenance, shortening/lengthening heat, CE work; W over all muscles),
/// optionally the integrated whole-body energy (J, plugin state).
#[derive(Debug, Clone)]
pub struct Instance {
    muscles: Vec<Muscle>,
    /// Each muscle's mapping, in the order of `muscles`.
    maps: Vec<MappedMuscle>,
    /// Each muscle's mass and id, in the order of `muscles`.
    outputs: Vec<Output>,
    /// The muscles' energy models by groups of [`LANES`], the last one padded with
    /// copies of its last muscle's model (lanes are independent: a padding lane changes
    /// no other lane's bits; its rates are not used).
    lanes: Vec<EnergyLanes<LANES>>,
    /// The largest control, activation and output addresses of the muscles.
    max_ctrl_adr: usize,
    max_act_adr: usize,
    max_out_adr: usize,
    nu: usize,
    names: Vec<String>,
    basal_w: f64,
    terms: bool,
    energy_out: bool,
    /// Actuators not measured, for the load-time warning.
    pub ignored: Vec<String>,
}

fn map_error(attribute: &'static str, actuator: &str, e: MapError) -> ConfigError {
    match e {
        MapError::Field { field, problem } => ConfigError::Actuator {
            attribute,
            actuator: actuator.into(),
            problem: format!("MJCF `{field}` {problem}"),
        },
        other => ConfigError::Actuator {
            attribute,
            actuator: actuator.into(),
            problem: other.to_string(),
        },
    }
}

impl Instance {
    /// Compiles the instance: every actuator with muscle dynamics and gain (and a muscle
    /// bias or none) is measured, with its `ft`/`mass` entries or the defaults.
    ///
    /// # Errors
    /// [`ConfigError`] for an `ft`/`mass` entry naming no actuator (or one that is not
    /// measured), MuJoCo parameters that give no muscle, or a model without muscles.
    pub fn new(config: &Config, actuators: &[ActuatorView]) -> Result<Self, ConfigError> {
        let measured =
            |a: &ActuatorView| a.muscle && a.muscle_bias.is_some() && a.act_adr.is_some();
        let keyed: Vec<(&'static str, Vec<&String>)> = match &config.table {
            Some(t) => vec![("muscles", t.actuators.keys().collect())],
            None => vec![
                ("ft", config.ft.keys().collect()),
                ("mass", config.mass.keys().collect()),
            ],
        };
        for (attribute, names) in keyed {
            for name in names {
                match actuators.iter().find(|a| &a.name == name) {
                    None => {
                        let known: Vec<&str> = actuators
                            .iter()
                            .filter(|a| measured(a))
                            .map(|a| a.name.as_str())
                            .collect();
                        return Err(ConfigError::Actuator {
                            attribute,
                            actuator: name.clone(),
                            problem: format!(
                                "is not an actuator of the model (its muscles: {})",
                                known.join(", ")
                            ),
                        });
                    }
                    Some(a) if !measured(a) => {
                        return Err(ConfigError::Actuator {
                            attribute,
                            actuator: name.clone(),
                            problem: "is not a muscle (muscle dynamics, gain and bias)".into(),
                        })
                    }
                    Some(_) => {}
                }
            }
        }
        let defaults = match &config.table {
            Some(t) => t.defaults,
            None => Defaults {
                ft_percent: config.ft_default,
                ..Defaults::default()
            },
        };
        let mut muscles = Vec::new();
        let mut maps = Vec::new();
        let mut ignored = Vec::new();
        for (id, a) in actuators.iter().enumerate() {
            let (Some(act_adr), Some(bias), true) = (a.act_adr, a.muscle_bias, a.muscle) else {
                ignored.push(a.name.clone());
                continue;
            };
            let (entry, attribute) = match &config.table {
                Some(t) => (t.actuators.get(&a.name).copied(), "muscles"),
                None => (
                    Some(ActuatorEntry {
                        ft_percent: config.ft.get(&a.name).copied().unwrap_or(config.ft_default),
                        mass: config
                            .mass
                            .get(&a.name)
                            .map_or(EntryMass::Default, |&m| EntryMass::Kg(m)),
                    }),
                    if config.mass.contains_key(&a.name) {
                        "mass"
                    } else {
                        "ft"
                    },
                ),
            };
            let map = MappedMuscle::new(
                &a.params,
                entry.as_ref(),
                &defaults,
                &config.energy,
                config.vmax_basis,
                CurveVersion::Mujoco3,
            )
            .map_err(|e| map_error(attribute, &a.name, e))?;
            muscles.push(Muscle {
                id,
                act_adr,
                ctrl_adr: a.ctrl_adr,
                out_adr: a.out_adr,
                passive: if bias { Passive::Muscle } else { Passive::None },
            });
            maps.push(map);
        }
        if muscles.is_empty() {
            return Err(ConfigError::NoMuscles);
        }
        let lanes = maps
            .chunks(LANES)
            .map(|g| EnergyLanes::new(std::array::from_fn(|i| *g[i.min(g.len() - 1)].energy())))
            .collect();
        let max = |f: fn(&Muscle) -> usize| muscles.iter().map(f).max().unwrap_or(0);
        let outputs = muscles
            .iter()
            .zip(&maps)
            .map(|(m, map)| Output {
                mass_kg: map.mass_kg,
                id: u32::try_from(m.id).expect("an actuator id fits in u32 (nu is a C int)"),
            })
            .collect();
        Ok(Instance {
            lanes,
            maps,
            outputs,
            max_ctrl_adr: max(|m| m.ctrl_adr),
            max_act_adr: max(|m| m.act_adr),
            max_out_adr: max(|m| m.out_adr),
            nu: actuators.len(),
            names: muscles
                .iter()
                .map(|m| actuators[m.id].name.clone())
                .collect(),
            muscles,
            basal_w: config.basal_w,
            terms: config.terms,
            energy_out: config.energy_out,
            ignored,
        })
    }

    /// Number of values of the sensor.
    pub fn dim(&self) -> usize {
        Self::dim_for(self.nu, self.terms, self.energy_out)
    }

    /// Number of values of the sensor for `nu` actuators and the output flags.
    pub fn dim_for(nu: usize, terms: bool, energy_out: bool) -> usize {
        1 + nu + 4 * usize::from(terms) + usize::from(energy_out)
    }

    /// Checks what can be checked before MuJoCo has compiled the actuators: every `ft`
    /// and `mass` entry names an actuator. Returns the sensor's size.
    ///
    /// # Errors
    /// [`ConfigError::Actuator`] naming the attribute and the unknown name.
    pub fn precheck(config: &Config, names: &[String]) -> Result<usize, ConfigError> {
        let keyed: Vec<(&'static str, Vec<&String>)> = match &config.table {
            Some(t) => vec![("muscles", t.actuators.keys().collect())],
            None => vec![
                ("ft", config.ft.keys().collect()),
                ("mass", config.mass.keys().collect()),
            ],
        };
        for (attribute, keys) in keyed {
            if let Some(name) = keys.into_iter().find(|k| !names.contains(k)) {
                return Err(ConfigError::Actuator {
                    attribute,
                    actuator: name.clone(),
                    problem: format!(
                        "is not an actuator of the model (its actuators: {})",
                        names.join(", ")
                    ),
                });
            }
        }
        Ok(Self::dim_for(names.len(), config.terms, config.energy_out))
    }

    /// The measured actuators' names, in actuator order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Index of the integrated energy in the output, if it is there.
    pub fn energy_index(&self) -> Option<usize> {
        self.energy_out.then(|| self.dim() - 1)
    }

    /// Evaluates every muscle from `mjData`'s arrays into `out` (`dim()` values):
    /// `ctrl` (by control address), `act`, and `length`, `velocity`, `force` (by output
    /// address); `energy_j` is the plugin state. Returns the whole-body power, W.
    ///
    /// A non-finite input (a diverged simulation, a NaN control) gives NaN outputs.
    #[allow(clippy::too_many_arguments)]
    pub fn compute(
        &self,
        ctrl: &[f64],
        act: &[f64],
        length: &[f64],
        velocity: &[f64],
        force: &[f64],
        energy_j: f64,
        out: &mut [f64],
    ) -> f64 {
        assert!(
            velocity.len() > self.max_out_adr && force.len() > self.max_out_adr,
            "Instance::compute: arrays shorter than the model's addresses"
        );
        self.compute_with(
            ctrl,
            act,
            length,
            // SAFETY: `out_adr` is a muscle's output address, at most the maximum
            // checked above.
            |_, out_adr| unsafe {
                (
                    *velocity.get_unchecked(out_adr),
                    *force.get_unchecked(out_adr),
                )
            },
            energy_j,
            out,
        )
    }

    /// The measured muscles' actuator ids, in the order [`Instance::compute_with`]
    /// numbers them.
    pub fn measured_ids(&self) -> Vec<usize> {
        self.muscles.iter().map(|m| m.id).collect()
    }

    /// As [`Instance::compute`], with each muscle's actuator velocity and force given by
    /// `velocity_force(k, out_adr)` for the `k`-th measured muscle (in
    /// [`Instance::measured_ids`] order) whose output address is `out_adr`.
    pub fn compute_with(
        &self,
        ctrl: &[f64],
        act: &[f64],
        length: &[f64],
        velocity_force: impl FnMut(usize, usize) -> (f64, f64),
        energy_j: f64,
        out: &mut [f64],
    ) -> f64 {
        // Every address the loop reads, checked once (so that the loop needs no bounds
        // checks): a panic, as an indexing error would be.
        assert!(
            ctrl.len() > self.max_ctrl_adr
                && act.len() > self.max_act_adr
                && length.len() > self.max_out_adr,
            "Instance::compute: arrays shorter than the model's addresses"
        );
        let given = Given {
            muscles: &self.muscles,
            maps: &self.maps,
            ctrl,
            act,
            length,
            velocity_force,
        };
        self.compute_states(given, energy_j, out)
    }

    /// As [`Instance::compute`], with the measured muscles' states given by `states`.
    pub(crate) fn compute_states(
        &self,
        mut states: impl MuscleStates,
        energy_j: f64,
        out: &mut [f64],
    ) -> f64 {
        let n = self.nu;
        // Every output the loop writes, checked once.
        assert!(
            out.len() >= self.dim(),
            "Instance::compute: output shorter than the sensor"
        );
        out[1..=n].fill(0.0);
        let mut sums = Sums::default();
        let mut rates = LaneRates::default();
        // One buffer for every group: a lane a group leaves unset (padding) keeps a
        // finite earlier state.
        let mut x = Lanes::RESTING;
        for (g, lanes) in self.lanes.iter().enumerate() {
            let first = g * LANES;
            self.group(
                lanes,
                first,
                &mut states,
                &mut x,
                out,
                &mut sums,
                &mut rates,
            );
        }
        let Sums {
            total,
            ha,
            hm,
            hsl,
            w,
        } = sums;
        let body = total + self.basal_w;
        out[0] = body;
        let mut i = n + 1;
        if self.terms {
            out[i..i + 4].copy_from_slice(&[ha, hm, hsl, w]);
            i += 4;
        }
        if self.energy_out {
            out[i] = energy_j;
        }
        body
    }
    /// The muscles of the group from the `first`-th (at most [`LANES`], the rest of
    /// `lanes` padding): their states into `lanes`, their powers into `out` and `sums`. The
    /// output addresses were checked by the caller.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn group(
        &self,
        lanes: &EnergyLanes<LANES>,
        first: usize,
        states: &mut impl MuscleStates,
        x: &mut Lanes,
        out: &mut [f64],
        sums: &mut Sums,
        rates: &mut LaneRates<LANES>,
    ) {
        let end = (first + LANES).min(self.outputs.len());
        // SAFETY: `first < end <= outputs.len()` (the groups cover the muscles).
        let group = unsafe { self.outputs.get_unchecked(first..end) };
        let mut bad = [false; LANES];
        states.states(first, group.len(), x, &mut bad);
        for (lane, _) in bad.iter().enumerate().filter(|(_, b)| **b) {
            // Its power is NaN; its terms are those of this resting state (no force).
            let resting = MuscleState {
                fiso: 0.0,
                ..MuscleSample::default().state
            };
            x.set(lane, &resting);
        }
        let lane_states = LaneStates {
            stim: &x.stim,
            act: &x.act,
            lce: &x.lce,
            lce_opt: &x.lce_opt,
            vce: &x.vce,
            fce: &x.fce,
            fiso: &x.fiso,
            // MuJoCo's passive force (0 where a muscle has none), so BHARGAVA04's α takes
            // active + passive fibre force as OpenSim's probes do.
            fpe: Some(&x.fpe),
        };
        lanes.rates(&lane_states, rates);
        for (lane, m) in group.iter().enumerate() {
            let k = m.mass_kg;
            let power = if bad[lane] {
                f64::NAN
            } else {
                rates.total[lane] * k
            };
            // SAFETY: `1 + id <= nu < dim() <= out.len()`, checked by the caller.
            unsafe { *out.get_unchecked_mut(1 + m.id as usize) = power };
            sums.total += power;
            if self.terms {
                sums.ha += rates.activation_heat[lane] * k;
                sums.hm += rates.maintenance_heat[lane] * k;
                sums.hsl += rates.sl_heat[lane] * k;
                sums.w += rates.work_rate[lane] * k;
            }
        }
    }
}

/// The measured muscles' states for [`Instance::compute_states`], by groups of
/// [`LANES`].
pub(crate) trait MuscleStates {
    /// The energy model's states of the `n` (≤ [`LANES`]) measured muscles from the
    /// `first`-th (in [`Instance::measured_ids`] order) into lanes `0..n` of `x`, with
    /// `bad[lane]` set where an input is not finite (that lane's state is then replaced
    /// by a resting one). Lanes from `n` on are padding: they may be left as they are
    /// (finite) or set to anything finite.
    fn states(&mut self, first: usize, n: usize, x: &mut Lanes, bad: &mut [bool; LANES]);
}

/// The states from `mjData`'s arrays and each muscle's velocity and force, through the
/// mapping ([`MappedMuscle::lane_state`]).
struct Given<'a, V> {
    muscles: &'a [Muscle],
    maps: &'a [MappedMuscle],
    ctrl: &'a [f64],
    act: &'a [f64],
    length: &'a [f64],
    velocity_force: V,
}

impl<V: FnMut(usize, usize) -> (f64, f64)> MuscleStates for Given<'_, V> {
    #[inline(always)]
    fn states(&mut self, first: usize, n: usize, x: &mut Lanes, bad: &mut [bool; LANES]) {
        for (lane, bad) in bad.iter_mut().enumerate().take(n) {
            let k = first + lane;
            // SAFETY: `k` < the number of muscles (the groups tile them), and every
            // address is at most the maximum `compute_with` checked.
            let state = unsafe {
                let m = self.muscles.get_unchecked(k);
                let (velocity, force) = (self.velocity_force)(k, m.out_adr);
                self.maps.get_unchecked(k).lane_state(
                    *self.ctrl.get_unchecked(m.ctrl_adr),
                    *self.act.get_unchecked(m.act_adr),
                    *self.length.get_unchecked(m.out_adr),
                    velocity,
                    force,
                    m.passive == Passive::None,
                )
            };
            match state {
                Some(s) => x.set(lane, &s),
                None => *bad = true,
            }
        }
    }
}

/// One group's states by field ([`LaneStates`] borrows them).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lanes {
    pub stim: [f64; LANES],
    pub act: [f64; LANES],
    pub lce: [f64; LANES],
    pub lce_opt: [f64; LANES],
    pub vce: [f64; LANES],
    pub fce: [f64; LANES],
    pub fiso: [f64; LANES],
    pub fpe: [f64; LANES],
}

impl Lanes {
    /// A resting muscle at its optimal length in every lane.
    const RESTING: Lanes = Lanes {
        stim: [0.0; LANES],
        act: [0.0; LANES],
        lce: [1.0; LANES],
        lce_opt: [1.0; LANES],
        vce: [0.0; LANES],
        fce: [0.0; LANES],
        fiso: [1.0; LANES],
        fpe: [0.0; LANES],
    };

    /// Stores one muscle's state in `lane`.
    #[inline(always)]
    pub fn set(&mut self, lane: usize, s: &MuscleState) {
        self.stim[lane] = s.stim;
        self.act[lane] = s.act;
        self.lce[lane] = s.lce;
        self.lce_opt[lane] = s.lce_opt;
        self.vce[lane] = s.vce;
        self.fce[lane] = s.fce;
        self.fiso[lane] = s.fiso;
        self.fpe[lane] = s.fpe;
    }
}

/// The sums over the muscles (in muscle order), W.
#[derive(Default)]
struct Sums {
    total: f64,
    ha: f64,
    hm: f64,
    hsl: f64,
    w: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn muscle(name: &str) -> ActuatorView {
        let prm = [0.75, 1.05, 200.0, 1.0, 0.5, 1.6, 1.5, 1.3, 1.2, 0.0];
        ActuatorView {
            name: name.into(),
            muscle: true,
            muscle_bias: Some(true),
            act_adr: None,
            ctrl_adr: 0,
            out_adr: 0,
            params: ActuatorParams {
                gainprm: prm,
                biasprm: prm,
                lengthrange: [0.1, 0.13],
                acc0: 10.0,
            },
        }
    }

    fn model() -> Vec<ActuatorView> {
        let mut motor = muscle("motor");
        motor.muscle = false;
        let mut a = muscle("a");
        a.act_adr = Some(0);
        (a.ctrl_adr, a.out_adr) = (1, 1);
        let mut b = muscle("b");
        b.act_adr = Some(1);
        (b.ctrl_adr, b.out_adr) = (2, 2);
        vec![motor, a, b]
    }

    fn config(pairs: &[(&str, &str)]) -> Config {
        Config::parse(|k| {
            pairs
                .iter()
                .find(|(key, _)| *key == k)
                .map(|(_, v)| v.to_string())
        })
        .unwrap()
    }

    #[test]
    fn control_and_output_addresses_are_used() {
        // As after an actuator with two controls and two outputs (the first "motor"):
        // the muscles' controls and outputs sit one further on than their ids.
        let c = config(&[("terms", "true")]);
        let plain = Instance::new(&c, &model()).unwrap();
        let mut shifted_model = model();
        for a in &mut shifted_model[1..] {
            a.ctrl_adr += 1;
            a.out_adr += 1;
        }
        let shifted = Instance::new(&c, &shifted_model).unwrap();
        let act = [0.4, 0.7];
        let mut want = vec![0.0; plain.dim()];
        plain.compute(
            &[1.0, 0.5, 0.8],
            &act,
            &[0.0, 0.115, 0.12],
            &[0.0, -0.05, 0.02],
            &[3.0, -50.0, -80.0],
            0.0,
            &mut want,
        );
        let mut got = vec![0.0; shifted.dim()];
        shifted.compute(
            &[1.0, 9.0, 0.5, 0.8],
            &act,
            &[0.0, 9.0, 0.115, 0.12],
            &[0.0, 9.0, -0.05, 0.02],
            &[3.0, 9.0, -50.0, -80.0],
            0.0,
            &mut got,
        );
        assert_eq!(got, want);
        assert!(want[2] > 0.0 && want[3] > 0.0);
    }

    #[test]
    fn outputs_sum_and_terms() {
        let c = config(&[
            ("terms", "true"),
            ("energy", "true"),
            ("basal", "10"),
            ("ft", "a:30"),
        ]);
        let inst = Instance::new(&c, &model()).unwrap();
        assert_eq!(inst.names(), ["a", "b"]);
        assert_eq!(inst.ignored, ["motor"]);
        assert_eq!(inst.dim(), 1 + 3 + 4 + 1);
        let mut out = vec![0.0; inst.dim()];
        let ctrl = [1.0, 0.5, 0.8];
        let act = [0.4, 0.7];
        let length = [0.0, 0.115, 0.12];
        let velocity = [0.0, -0.05, 0.02];
        let force = [3.0, -50.0, -80.0];
        let p = inst.compute(&ctrl, &act, &length, &velocity, &force, 7.5, &mut out);
        assert_eq!(p, out[0]);
        assert_eq!(out[1], 0.0); // the motor
        assert!((out[0] - (out[2] + out[3] + 10.0)).abs() < 1e-12);
        let terms: f64 = out[4..8].iter().sum();
        assert!((terms - (out[2] + out[3])).abs() < 1e-9 * out[0], "{out:?}");
        assert_eq!(out[8], 7.5);
        assert_eq!(inst.energy_index(), Some(8));
        // A NaN input gives NaN, not a panic.
        let p = inst.compute(
            &ctrl,
            &act,
            &[0.0, f64::NAN, 0.12],
            &velocity,
            &force,
            0.0,
            &mut out,
        );
        assert!(p.is_nan() && out[2].is_nan() && out[3].is_finite());
        let names: Vec<String> = model().iter().map(|a| a.name.clone()).collect();
        assert_eq!(Instance::precheck(&c, &names), Ok(inst.dim()));
        let e = Instance::precheck(&config(&[("mass", "q:1")]), &names).unwrap_err();
        assert!(
            e.to_string().contains("attribute `mass`: actuator `q`"),
            "{e}"
        );
    }

    /// BHARGAVA04's α takes MuJoCo's passive force with the active one (OpenSim's
    /// convention): the plugin's power of a stretched, shortening muscle is the mapping's
    /// sample with FPE, not the one without.
    #[test]
    fn bhargava04_alpha_takes_mujocos_passive_force() {
        for kind in ["bhargava04", "bhargava04-force-dependent"] {
            let inst = Instance::new(&config(&[("model", kind)]), &model()).unwrap();
            // Muscle b stretched to L = 1.15 (MuJoCo's passive force acts), shortening.
            let (ctrl, act) = ([1.0, 0.5, 0.8], [0.4, 0.7]);
            let (length, velocity, force) = ([0.0, 0.115, 0.14], [0.0, -0.05, -0.03], -80.0);
            let mut out = vec![0.0; inst.dim()];
            inst.compute(
                &ctrl,
                &act,
                &length,
                &velocity,
                &[3.0, -50.0, force],
                0.0,
                &mut out,
            );
            let b = &inst.maps[1];
            let mut sample = MuscleSample::default();
            b.sample_into(0.8, 0.7, 0.14, -0.03, force, &mut sample)
                .unwrap();
            let passive = -b.passive_force(0.14);
            assert!(passive > 10.0, "{passive}");
            // (the curve's passive force and the bias formula's agree to rounding)
            assert!((sample.state.fpe - passive).abs() <= 1e-12 * passive);
            assert!(
                (out[3] - sample.power_w).abs() <= 1e-12 * sample.power_w,
                "{kind}"
            );
            let mass = sample.power_w / sample.rates.total;
            let active_only = b.energy().rates(&MuscleState {
                fpe: 0.0,
                ..sample.state
            });
            assert!(
                out[3] - active_only.total * mass > 1e-3,
                "{kind}: {} vs {}",
                out[3],
                active_only.total * mass
            );
        }
    }

    #[test]
    fn entries_must_name_measured_muscles() {
        for (pairs, needle) in [
            (
                vec![("ft", "zz:30")],
                "attribute `ft`: actuator `zz`: is not an actuator",
            ),
            (
                vec![("mass", "motor:1")],
                "attribute `mass`: actuator `motor`: is not a muscle",
            ),
        ] {
            let e = Instance::new(&config(&pairs), &model())
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle), "{e}");
        }
        let mut m = model();
        m[1].params.lengthrange = [0.1, 0.1];
        let e = Instance::new(&config(&[]), &m).unwrap_err().to_string();
        assert!(e.contains("actuator `a`: MJCF `lengthrange`"), "{e}");
        let e = Instance::new(&config(&[]), &m[..1]).unwrap_err();
        assert_eq!(e, ConfigError::NoMuscles);
    }
}
