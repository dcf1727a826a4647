//! The plugin's `<config key=… value=…/>` attributes, parsed and checked (pure Rust).

use std::collections::BTreeMap;

use metab_energy::{Bhargava04Shortening, EnergyModel, EnergyOptions};
use metab_mujoco_map::{MuscleTable, VmaxBasis};
use thiserror::Error;

/// The largest whole-body basal rate, W, `basal` accepts (issue #26, item 11: `1e308`
/// made the energy inf): a hundred times a person's resting rate.
pub const MAX_BASAL_W: f64 = 1e4;

/// The attributes the plugin declares to MuJoCo, in order.
pub const ATTRIBUTES: [&str; 10] = [
    "muscles",
    "model",
    "aerobic_factor",
    "basal",
    "vmax_basis",
    "ft",
    "ft_default",
    "mass",
    "terms",
    "energy",
];

/// A bad configuration or model, naming the attribute (or actuator) at fault.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// An attribute's value cannot be used.
    #[error("attribute `{attribute}`: {problem}")]
    Attribute {
        /// The attribute (`<config key=…>`).
        attribute: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// A name-keyed attribute's entry for one actuator is wrong.
    #[error("attribute `{attribute}`: actuator `{actuator}`: {problem}")]
    Actuator {
        /// The attribute (`ft` or `mass`).
        attribute: &'static str,
        /// The actuator name given.
        actuator: String,
        /// What is wrong.
        problem: String,
    },
    /// The model has no actuator with muscle dynamics and gain.
    #[error(
        "the model has no actuator with muscle dynamics and muscle gain (<muscle>, or \
         <general dyntype=\"muscle\" gaintype=\"muscle\">): nothing to measure"
    )]
    NoMuscles,
}

/// The checked configuration of one plugin instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Energy-model options (model, aerobic factor S; the rest at their defaults).
    pub energy: EnergyOptions,
    /// Whole-body basal rate added to the muscles' power, W (default 0).
    pub basal_w: f64,
    /// How MuJoCo's `vmax` relates to the energy model's ṼMAX.
    pub vmax_basis: VmaxBasis,
    /// %FT by actuator name.
    pub ft: BTreeMap<String, f64>,
    /// %FT of actuators not in `ft` (default 50).
    pub ft_default: f64,
    /// Mass, kg, by actuator name (others: UMB03's F0/σ·ρ·L0).
    pub mass: BTreeMap<String, f64>,
    /// Whether the four energy terms (activation, maintenance, shortening/lengthening
    /// heat, CE work; W, all muscles) follow the per-actuator powers.
    pub terms: bool,
    /// Whether the integrated energy (J, plugin state) comes last.
    pub energy_out: bool,
    /// The per-actuator TOML file of `metab mujoco-muscles --muscles` (attribute
    /// `muscles`, a path; a relative one is taken from the process's working directory,
    /// since MuJoCo 3.17 gives plugins no model-file folder), when given: its `[energy]`, `[adapter]`, `[defaults]` and
    /// `[actuators.NAME]` replace `model`, `aerobic_factor`, `vmax_basis`, `ft`,
    /// `ft_default` and `mass`.
    pub table: Option<MuscleTable>,
}

fn attr(attribute: &'static str, problem: impl Into<String>) -> ConfigError {
    ConfigError::Attribute {
        attribute,
        problem: problem.into(),
    }
}

fn number(attribute: &'static str, text: &str) -> Result<f64, ConfigError> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| attr(attribute, format!("\"{text}\" is not a number")))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(attr(
            attribute,
            format!("\"{text}\" is not a finite number"),
        ))
    }
}

fn flag(attribute: &'static str, text: Option<&str>) -> Result<bool, ConfigError> {
    match text.map(str::trim) {
        None | Some("") | Some("false") | Some("0") => Ok(false),
        Some("true") | Some("1") => Ok(true),
        Some(other) => Err(attr(attribute, format!("\"{other}\" is not true or false"))),
    }
}

fn percent(attribute: &'static str, actuator: Option<&str>, v: f64) -> Result<f64, ConfigError> {
    if (0.0..=100.0).contains(&v) {
        return Ok(v);
    }
    let problem = format!("fibre-type fraction {v} % is outside 0 to 100");
    Err(match actuator {
        Some(a) => ConfigError::Actuator {
            attribute,
            actuator: a.into(),
            problem,
        },
        None => attr(attribute, problem),
    })
}

/// The absolute path a `muscles` path is read from (relative paths: from the working
/// directory), for messages.
fn absolute(path: &str) -> String {
    std::path::absolute(path)
        .map_or_else(|_| path.to_string(), |p| format!("tried {}", p.display()))
}

/// `name:value name:value …` (whitespace, `,` or `;` between entries).
fn keyed(attribute: &'static str, text: &str) -> Result<BTreeMap<String, f64>, ConfigError> {
    let mut out = BTreeMap::new();
    for item in text
        .split(|c: char| c.is_whitespace() || c == ',' || c == ';')
        .filter(|s| !s.is_empty())
    {
        let Some((name, value)) = item.rsplit_once(':') else {
            return Err(attr(
                attribute,
                format!("entry \"{item}\" is not `actuator:value`"),
            ));
        };
        let v: f64 = value.parse().map_err(|_| ConfigError::Actuator {
            attribute,
            actuator: name.into(),
            problem: format!("\"{value}\" is not a number"),
        })?;
        if !v.is_finite() {
            return Err(ConfigError::Actuator {
                attribute,
                actuator: name.into(),
                problem: format!("\"{value}\" is not a finite number"),
            });
        }
        if out.insert(name.to_string(), v).is_some() {
            return Err(ConfigError::Actuator {
                attribute,
                actuator: name.into(),
                problem: "is given twice".into(),
            });
        }
    }
    Ok(out)
}

impl Config {
    /// Parses the attributes; `get(name)` is the attribute's value (`None` or empty when
    /// not set).
    ///
    /// # Errors
    /// [`ConfigError`] naming the first bad attribute.
    pub fn parse(get: impl Fn(&str) -> Option<String>) -> Result<Self, ConfigError> {
        let get = |k: &str| get(k).filter(|v| !v.trim().is_empty());
        let table = match get("muscles") {
            None => None,
            Some(path) => {
                let path = path.trim();
                if let Some(other) = [
                    "model",
                    "aerobic_factor",
                    "vmax_basis",
                    "ft",
                    "ft_default",
                    "mass",
                ]
                .into_iter()
                .find(|k| get(k).is_some())
                {
                    return Err(attr(
                        "muscles",
                        format!(
                            "give either the file or `{other}` (the file's [energy], [adapter], \
                             [defaults] and [actuators] set it)"
                        ),
                    ));
                }
                let text = std::fs::read_to_string(path).map_err(|e| {
                    attr(
                        "muscles",
                        format!(
                            "cannot read \"{path}\" ({}): {e}{}",
                            absolute(path),
                            if std::path::Path::new(path).is_relative() {
                                "; a relative path is taken from the working directory, \
                                 not the model's folder (MuJoCo does not tell plugins \
                                 where the model file is): give an absolute path"
                            } else {
                                ""
                            }
                        ),
                    )
                })?;
                Some(
                    MuscleTable::from_toml_str(&text)
                        .map_err(|e| attr("muscles", format!("{path}: {e}")))?,
                )
            }
        };
        let model = match get("model") {
            None => EnergyModel::Umb03,
            Some(v) => match v.trim().to_ascii_lowercase().as_str() {
                "bhargava04-force-dependent" | "bhargava04_force_dependent" => {
                    EnergyModel::Bhargava04 {
                        shortening: Bhargava04Shortening::ForceDependent,
                    }
                }
                name => name.parse().map_err(|_| {
                    attr(
                        "model",
                        format!(
                            "\"{v}\" is not an energy model: umb03 (default), umb10, \
                             uchida16, bhargava04 or bhargava04-force-dependent"
                        ),
                    )
                })?,
            },
        };
        let mut energy = EnergyOptions::default().with_model(model);
        if let Some(v) = get("aerobic_factor") {
            let s = number("aerobic_factor", &v)?;
            if s <= 0.0 {
                return Err(attr("aerobic_factor", format!("S = {s} must be > 0")));
            }
            energy = energy.with_aerobic_factor(s);
        }
        energy
            .validate()
            .map_err(|e| attr("aerobic_factor", e.to_string()))?;
        let basal_w = match get("basal") {
            None => 0.0,
            Some(v) => {
                let b = number("basal", &v)?;
                if !(0.0..=MAX_BASAL_W).contains(&b) {
                    return Err(attr(
                        "basal",
                        format!("{b:e} W must be in [0, {MAX_BASAL_W}] W"),
                    ));
                }
                b
            }
        };
        let vmax_basis = match get("vmax_basis").as_deref().map(str::trim) {
            None | Some("muscle_model") | Some("muscle-model") => VmaxBasis::MuscleModel,
            Some("umb03") => VmaxBasis::Umb03,
            Some(other) => {
                return Err(attr(
                    "vmax_basis",
                    format!("\"{other}\" is not muscle_model (default) or umb03"),
                ))
            }
        };
        let ft = keyed("ft", &get("ft").unwrap_or_default())?;
        for (name, &v) in &ft {
            percent("ft", Some(name), v)?;
        }
        let ft_default = match get("ft_default") {
            None => 50.0,
            Some(v) => percent("ft_default", None, number("ft_default", &v)?)?,
        };
        let mass = keyed("mass", &get("mass").unwrap_or_default())?;
        for (name, &v) in &mass {
            if v <= 0.0 {
                return Err(ConfigError::Actuator {
                    attribute: "mass",
                    actuator: name.clone(),
                    problem: format!("mass {v} kg must be > 0"),
                });
            }
        }
        if let Some(t) = &table {
            return Ok(Config {
                energy: t.energy,
                basal_w,
                vmax_basis: t.adapter.vmax_basis,
                ft: BTreeMap::new(),
                ft_default: t.defaults.ft_percent,
                mass: BTreeMap::new(),
                terms: flag("terms", get("terms").as_deref())?,
                energy_out: flag("energy", get("energy").as_deref())?,
                table,
            });
        }
        Ok(Config {
            table: None,
            energy,
            basal_w,
            vmax_basis,
            ft,
            ft_default,
            mass,
            terms: flag("terms", get("terms").as_deref())?,
            energy_out: flag("energy", get("energy").as_deref())?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(pairs: &[(&str, &str)]) -> Result<Config, ConfigError> {
        Config::parse(|k| {
            pairs
                .iter()
                .find(|(key, _)| *key == k)
                .map(|(_, v)| v.to_string())
        })
    }

    #[test]
    fn defaults_and_values() {
        let c = parse(&[]).unwrap();
        assert_eq!(c.energy, EnergyOptions::default());
        assert_eq!(
            (c.basal_w, c.ft_default, c.terms, c.energy_out),
            (0.0, 50.0, false, false)
        );
        let c = parse(&[
            ("model", "UMB10"),
            ("aerobic_factor", "1.0"),
            ("basal", "80"),
            ("ft", "a:40, b:60;c:0"),
            ("mass", "a:0.2"),
            ("terms", "true"),
            ("energy", "1"),
            ("vmax_basis", "umb03"),
        ])
        .unwrap();
        assert_eq!(c.energy.model, EnergyModel::Umb10);
        assert_eq!(c.energy.aerobic_factor, 1.0);
        assert_eq!(c.basal_w, 80.0);
        assert_eq!(c.ft.len(), 3);
        assert_eq!(c.ft["b"], 60.0);
        assert_eq!(c.mass["a"], 0.2);
        assert!(c.terms && c.energy_out);
        assert_eq!(c.vmax_basis, VmaxBasis::Umb03);
    }

    /// `basal` has a physical range, as the other keys have (issue #26, item 11).
    #[test]
    fn basal_is_bounded() {
        for bad in ["1e308", "inf", "1e5", "-1", "nan"] {
            let e = parse(&[("basal", bad)]).unwrap_err().to_string();
            assert!(e.contains("basal"), "{bad}: {e}");
        }
        assert_eq!(parse(&[("basal", "1e4")]).unwrap().basal_w, 1e4);
    }

    #[test]
    fn muscles_file() {
        let dir = std::env::temp_dir().join(format!("metab-plugin-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("good.toml");
        std::fs::write(
            &good,
            "[energy]\nmodel = \"umb10\"\naerobic_factor = 1.2\n[actuators.a]\nft_percent = 30\n",
        )
        .unwrap();
        let bad = dir.join("bad.toml");
        std::fs::write(&bad, "[actuators.a]\nft_percent = 130\n").unwrap();
        let g = good.to_string_lossy().into_owned();
        let c = parse(&[("muscles", &g), ("terms", "true")]).unwrap();
        assert_eq!(c.energy.model, EnergyModel::Umb10);
        assert_eq!(c.energy.aerobic_factor, 1.2);
        assert!(c.terms);
        assert_eq!(c.table.as_ref().unwrap().actuators["a"].ft_percent, 30.0);
        let b = bad.to_string_lossy().into_owned();
        for (pairs, needle) in [
            (vec![("muscles", b.as_str())], "attribute `muscles`: "),
            (
                vec![("muscles", g.as_str()), ("model", "umb03")],
                "give either the file or `model`",
            ),
            (vec![("muscles", "/nonexistent/x.toml")], "cannot read"),
            (
                vec![("muscles", "no-such-dir/x.toml")],
                "not the model's folder",
            ),
        ] {
            let e = parse(&pairs).unwrap_err().to_string();
            assert!(e.contains(needle), "{e}");
        }
        let e = parse(&[("muscles", b.as_str())]).unwrap_err().to_string();
        assert!(e.contains("ft_percent"), "{e}");
        // A relative path is read from the working directory, and the message says where.
        let e = parse(&[("muscles", "no-such-dir/x.toml")])
            .unwrap_err()
            .to_string();
        let tried = std::env::current_dir().unwrap().join("no-such-dir/x.toml");
        assert!(e.contains(&format!("(tried {})", tried.display())), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn each_bad_value_names_its_attribute() {
        for (pairs, needle) in [
            (vec![("model", "umb99")], "attribute `model`"),
            (vec![("aerobic_factor", "-1")], "attribute `aerobic_factor`"),
            (
                vec![("aerobic_factor", "fast")],
                "attribute `aerobic_factor`",
            ),
            (vec![("basal", "-3")], "attribute `basal`"),
            (vec![("ft", "a:140")], "attribute `ft`: actuator `a`"),
            (vec![("ft", "a")], "attribute `ft`"),
            (vec![("ft", "a:1 a:2")], "given twice"),
            (vec![("ft_default", "101")], "attribute `ft_default`"),
            (vec![("mass", "b:-0.1")], "attribute `mass`: actuator `b`"),
            (vec![("mass", "b:x")], "attribute `mass`: actuator `b`"),
            (vec![("terms", "yes")], "attribute `terms`"),
            (vec![("vmax_basis", "fast")], "attribute `vmax_basis`"),
        ] {
            let e = parse(&pairs).unwrap_err().to_string();
            assert!(e.contains(needle), "{pairs:?}: {e}");
        }
    }
}
