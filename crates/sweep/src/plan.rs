//! The sweep's plan: speeds × seeds, one optimisation task each, and the folder layout.

use std::path::{Path, PathBuf};

use metab_optimise::driver::RunSpec;
use serde::{Deserialize, Serialize};

use crate::error::SweepError;
use crate::files::{read_json_if_exists, write_json_atomic};
use crate::{PLAN_FILE, TASKS_DIR, TASK_FILE};

/// Version of the plan's layout.
pub const PLAN_VERSION: u32 = 1;
/// At most this many speeds (a typo guard: `0.8:1.6:0.0001`).
pub const MAX_SPEEDS: usize = 1000;

/// Parses `--speeds`: `LO:HI:STEP` (inclusive, e.g. `0.8:1.6:0.1` = 9 speeds) or a comma
/// list (`1.0,1.2,1.4`). Speeds are rounded to 1 mm/s, so `0.8 + 3·0.1` is 1.1.
///
/// # Errors
/// Not numbers, a step ≤ 0, `HI < LO`, speeds ≤ 0, repeated speeds, more than
/// [`MAX_SPEEDS`].
pub fn parse_speeds(text: &str) -> Result<Vec<f64>, SweepError> {
    let bad = |why: &str| {
        SweepError::InvalidArgument(format!(
            "--speeds {text:?}: {why} (expected LO:HI:STEP such as 0.8:1.6:0.1, or a list such as 1.0,1.2)"
        ))
    };
    let num = |s: &str| -> Result<f64, SweepError> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| bad(&format!("{s:?} is not a number")))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(bad("not finite"))
        }
    };
    let round = |v: f64| (v * 1000.0).round() / 1000.0;
    let parts: Vec<&str> = text.split(':').collect();
    let speeds: Vec<f64> = match parts.as_slice() {
        [lo, hi, step] => {
            let (lo, hi, step) = (num(lo)?, num(hi)?, num(step)?);
            if step <= 0.0 {
                return Err(bad("the step must be positive"));
            }
            if hi < lo {
                return Err(bad("HI is below LO"));
            }
            let n = ((hi - lo) / step + 1e-9).floor() + 1.0;
            if n > MAX_SPEEDS as f64 {
                return Err(bad(&format!("more than {MAX_SPEEDS} speeds")));
            }
            (0..n as usize)
                .map(|i| round(lo + i as f64 * step))
                .collect()
        }
        [list] => list
            .split(',')
            .map(|s| num(s).map(round))
            .collect::<Result<_, _>>()?,
        _ => return Err(bad("one or three fields")),
    };
    if speeds.is_empty() {
        return Err(bad("no speeds"));
    }
    if let Some(v) = speeds.iter().find(|v| **v <= 0.0) {
        return Err(bad(&format!("speed {v} is not positive")));
    }
    let mut sorted = speeds.clone();
    sorted.sort_by(f64::total_cmp);
    if sorted.windows(2).any(|w| w[0] == w[1]) {
        return Err(bad("a speed is repeated"));
    }
    if speeds.len() > MAX_SPEEDS {
        return Err(bad(&format!("more than {MAX_SPEEDS} speeds")));
    }
    Ok(speeds)
}

/// What defines a sweep (`plan.json`): a re-run with the same plan continues it, another
/// plan in the same folder is refused.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepPlan {
    /// [`PLAN_VERSION`].
    pub version: u32,
    /// Target speeds, m/s.
    pub speeds: Vec<f64>,
    /// Seeds (each speed runs every seed).
    pub seeds: Vec<u64>,
    /// The search every task runs, as `metab walk optimise` would with the sweep's
    /// `--settings`, `--budget`, model and muscles; each task replaces the target speed
    /// and the seed (and the command).
    pub base: RunSpec,
}

/// One task of a sweep (`tasks/task-K/task.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// Index K (the Slurm array index): speed index × seeds + seed index.
    pub index: usize,
    /// Target speed, m/s.
    pub speed_m_per_s: f64,
    /// Seed.
    pub seed: u64,
    /// The search: `base` with this speed and seed.
    pub spec: RunSpec,
    /// The `metab walk optimise` command that runs the same search.
    pub equivalent_command: String,
}

impl SweepPlan {
    /// A plan of `speeds` × seeds `1..=seeds` on `base`.
    ///
    /// # Errors
    /// No seeds, no speeds, settings the problem refuses at one of the speeds.
    pub fn new(speeds: Vec<f64>, seeds: u64, base: RunSpec) -> Result<Self, SweepError> {
        if seeds == 0 {
            return Err(SweepError::InvalidArgument(
                "--seeds must be at least 1".into(),
            ));
        }
        if speeds.is_empty() {
            return Err(SweepError::InvalidArgument("no speeds".into()));
        }
        let plan = SweepPlan {
            version: PLAN_VERSION,
            speeds,
            seeds: (1..=seeds).collect(),
            base,
        };
        for t in plan.tasks() {
            t.spec.settings.validate().map_err(|e| {
                SweepError::InvalidArgument(format!("at {} m/s: {e}", t.speed_m_per_s))
            })?;
        }
        Ok(plan)
    }

    /// The tasks, speed-major (task K = speed K / seeds, seed K % seeds).
    pub fn tasks(&self) -> Vec<TaskSpec> {
        let mut out = Vec::with_capacity(self.speeds.len() * self.seeds.len());
        for &v in &self.speeds {
            for &seed in &self.seeds {
                let index = out.len();
                let mut spec = self.base.clone();
                spec.settings.target_speed_m_per_s = v;
                spec.seed = seed;
                let equivalent_command = equivalent_command(&spec);
                spec.command = format!("metab walk sweep, task {index}: {equivalent_command}");
                out.push(TaskSpec {
                    index,
                    speed_m_per_s: v,
                    seed,
                    spec,
                    equivalent_command,
                });
            }
        }
        out
    }
}

/// The `metab walk optimise` command of a task's search (settings as `--settings`).
fn equivalent_command(spec: &RunSpec) -> String {
    use metab_optimise::driver::Budget;
    let budget = match spec.budget {
        Budget::Evaluations(n) => n.to_string(),
        Budget::Seconds(s) => format!("{s}s"),
    };
    let mut c = format!(
        "metab walk optimise --speed {} --seed {} --budget {budget} --settings SETTINGS",
        spec.settings.target_speed_m_per_s, spec.seed
    );
    if let Some(p) = &spec.popsize {
        c += &format!(" --popsize {p}");
    }
    if let Some(m) = &spec.model.mjcf {
        c += &format!(" --model {}", m.display());
    }
    if let Some(m) = &spec.model.muscles {
        c += &format!(" --muscles {}", m.display());
    }
    c
}

/// The folder of task `index` in sweep folder `dir`.
pub fn task_dir(dir: &Path, index: usize) -> PathBuf {
    dir.join(TASKS_DIR).join(format!("task-{index}"))
}

/// Writes the plan and the task folders into `dir`, or checks that `dir` already holds
/// this very plan (a re-run continues it).
///
/// # Errors
/// [`SweepError::DifferentSweep`]; an unwritable folder.
pub fn prepare(dir: &Path, plan: &SweepPlan) -> Result<Vec<TaskSpec>, SweepError> {
    let plan_path = dir.join(PLAN_FILE);
    match read_json_if_exists::<SweepPlan>(&plan_path) {
        Ok(Some(old)) => {
            if old != *plan {
                return Err(SweepError::DifferentSweep {
                    dir: dir.to_owned(),
                    what: describe_difference(&old, plan),
                });
            }
        }
        Ok(None) => {}
        Err(SweepError::Json { .. }) => {
            return Err(SweepError::DifferentSweep {
                dir: dir.to_owned(),
                what: format!("{} is not a plan this metab reads", plan_path.display()),
            })
        }
        Err(e) => return Err(e),
    }
    std::fs::create_dir_all(dir).map_err(SweepError::io(dir))?;
    let tasks = plan.tasks();
    for t in &tasks {
        let d = task_dir(dir, t.index);
        std::fs::create_dir_all(&d).map_err(SweepError::io(&d))?;
        let p = d.join(TASK_FILE);
        if !p.exists() {
            write_json_atomic(&p, t)?;
        }
    }
    if !plan_path.exists() {
        write_json_atomic(&plan_path, plan)?;
    }
    Ok(tasks)
}

/// Reads the plan of the sweep in `dir`.
///
/// # Errors
/// [`SweepError::NoSweep`]; an unreadable plan.
pub fn read_plan(dir: &Path) -> Result<SweepPlan, SweepError> {
    read_json_if_exists(&dir.join(PLAN_FILE))?.ok_or_else(|| SweepError::NoSweep {
        dir: dir.to_owned(),
    })
}

fn describe_difference(old: &SweepPlan, new: &SweepPlan) -> String {
    if old.speeds != new.speeds {
        format!("speeds {:?}, not {:?}", old.speeds, new.speeds)
    } else if old.seeds != new.seeds {
        format!("{} seeds, not {}", old.seeds.len(), new.seeds.len())
    } else if old.base.budget != new.base.budget {
        format!("budget {:?}, not {:?}", old.base.budget, new.base.budget)
    } else if old.base.settings != new.base.settings {
        "other settings".into()
    } else if old.base.model != new.base.model {
        "other model files".into()
    } else {
        "other solver options".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_ranges_are_inclusive_and_rounded() {
        let v = parse_speeds("0.8:1.6:0.1").unwrap();
        assert_eq!(v.len(), 9);
        assert_eq!(v[3], 1.1);
        assert_eq!(v[8], 1.6);
        assert_eq!(parse_speeds("1.2").unwrap(), vec![1.2]);
        assert_eq!(parse_speeds("1.0, 1.3").unwrap(), vec![1.0, 1.3]);
    }

    #[test]
    fn bad_speeds_are_clear_errors() {
        for (bad, why) in [
            ("1.6:0.8:0.1", "HI is below LO"),
            ("0.8:1.6:0", "step must be positive"),
            ("0.8:1.6", "one or three fields"),
            ("fast", "not a number"),
            ("0.8:1.6:0.00001", "more than"),
            ("0,1", "not positive"),
            ("1.2,1.2", "repeated"),
            ("nan", "not finite"),
        ] {
            let e = parse_speeds(bad).unwrap_err().to_string();
            assert!(e.contains(why), "{bad}: {e}");
        }
    }
}
