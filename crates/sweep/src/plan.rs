//! The sweep's plan: speeds × seeds, one optimisation task each, and the folder layout.

use std::path::{Path, PathBuf};

use metab_optimise::driver::RunSpec;
use metab_optimise::staged::{StagedSpec, StepTimeRule};
use serde::{Deserialize, Serialize};

use crate::error::SweepError;
use crate::files::{read_json_if_exists, write_json_atomic};
use crate::{PLAN_FILE, TASKS_DIR, TASK_FILE};

/// Version of the plan's layout.
pub const PLAN_VERSION: u32 = 2;
/// At most this many speeds (a typo guard: `0.8:1.6:0.0001`).
pub const MAX_SPEEDS: usize = 1000;
/// At most this many seeds per speed (a typo guard, as [`MAX_SPEEDS`]: `--seeds 1000000`
/// once wrote a million task folders, and `--seeds 18446744073709551615` panicked).
pub const MAX_SEEDS: u64 = 1000;
/// At most this many tasks (speeds × seeds) in one sweep.
pub const MAX_TASKS: usize = 20_000;
/// From this many tasks on, [`prepare_with_progress`] reports how far it got.
pub const PROGRESS_FROM_TASKS: usize = 500;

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

/// Whether a task starts from a neighbouring speed's best gait.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WarmStart {
    /// Every task starts from the EMG-timed start (the default): tasks are independent.
    #[default]
    Off,
    /// Outward from the speed nearest [`WARM_ANCHOR_M_PER_S`]: that speed's tasks start
    /// from the EMG start; a task at a faster speed starts (stage 1) from the best gait
    /// (lowest final cost, ties to the lower task) of the next slower speed, one at a
    /// slower speed from that of the next faster speed. Recorded as each task's
    /// [`TaskSpec::depends_on`]; a task runs only after those finished.
    Neighbour,
}

/// The speed the warm-start chain grows from, m/s (the shipped gait's).
pub const WARM_ANCHOR_M_PER_S: f64 = 1.2;

impl std::str::FromStr for WarmStart {
    type Err = SweepError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "off" => Ok(WarmStart::Off),
            "neighbour" | "neighbor" => Ok(WarmStart::Neighbour),
            o => Err(SweepError::InvalidArgument(format!(
                "--warm-start {o:?}: expected off or neighbour"
            ))),
        }
    }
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
    /// What every task's staged search shares (the sweep's `--settings`, model and
    /// muscles, popsize); each task sets the target speed and the seed.
    pub base: RunSpec,
    /// How each speed's step time is prescribed.
    pub step_time: StepTimeRule,
    /// That rule in words, with its sources.
    pub step_time_relation: String,
    /// Evaluations of the three stages of each task ([`StagedSpec::walk`]).
    pub budgets: [u64; 3],
    /// Warm start from the neighbouring speed.
    #[serde(default)]
    pub warm_start: WarmStart,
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
    /// The prescribed step time, s.
    pub step_time_s: f64,
    /// The staged search: the three stages at this speed, step time and seed.
    pub search: StagedSpec,
    /// The `metab walk search` command that runs the same search (without a warm start).
    pub equivalent_command: String,
    /// Tasks whose results this one starts from (warm start; empty otherwise): it starts
    /// from the best of them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub depends_on: Vec<usize>,
}

impl SweepPlan {
    /// A plan of `speeds` × the seeds of `seeds` (e.g. `1..=3`) on `base`, each task the staged search at
    /// the step time `step_time` gives its speed, with stage budgets `budgets`.
    ///
    /// # Errors
    /// No seeds, no speeds, a step time out of range, settings or budgets the search
    /// refuses at one of the speeds.
    pub fn new(
        speeds: Vec<f64>,
        seeds: std::ops::RangeInclusive<u64>,
        base: RunSpec,
        step_time: StepTimeRule,
        budgets: [u64; 3],
        warm_start: WarmStart,
    ) -> Result<Self, SweepError> {
        if seeds.is_empty() {
            return Err(SweepError::InvalidArgument(
                "--seeds must be at least 1".into(),
            ));
        }
        if speeds.is_empty() {
            return Err(SweepError::InvalidArgument("no speeds".into()));
        }
        // (an inclusive range of u64 can hold 2^64 seeds: count without overflow)
        let n_seeds = seeds.end().abs_diff(*seeds.start()).saturating_add(1);
        if n_seeds > MAX_SEEDS {
            return Err(SweepError::InvalidArgument(format!(
                "--seeds {n_seeds}: at most {MAX_SEEDS} seeds per speed"
            )));
        }
        let n_tasks = speeds.len().saturating_mul(n_seeds as usize);
        if n_tasks > MAX_TASKS {
            return Err(SweepError::InvalidArgument(format!(
                "{} speeds x --seeds {n_seeds} = {n_tasks} tasks: at most {MAX_TASKS} in one sweep",
                speeds.len()
            )));
        }
        let plan = SweepPlan {
            version: PLAN_VERSION,
            speeds,
            seeds: seeds.collect(),
            base,
            step_time,
            step_time_relation: step_time.describe(),
            budgets,
            warm_start,
        };
        plan.try_tasks()?;
        Ok(plan)
    }

    /// The tasks, speed-major (task K = speed K / seeds, seed K % seeds).
    ///
    /// # Panics
    /// Never for a plan made by [`SweepPlan::new`] (it checks every task); a `plan.json`
    /// edited into one it refuses fails in [`read_plan`] instead.
    pub fn tasks(&self) -> Vec<TaskSpec> {
        self.try_tasks()
            .expect("a plan that SweepPlan::new or read_plan accepted")
    }

    /// The tasks, or why a speed's search is refused.
    ///
    /// # Errors
    /// A step time out of range, settings or budgets the search refuses.
    pub fn try_tasks(&self) -> Result<Vec<TaskSpec>, SweepError> {
        let at = |v: f64| {
            move |e: metab_optimise::OptimiseError| {
                SweepError::InvalidArgument(format!("at {v} m/s: {e}"))
            }
        };
        let deps = self.dependencies();
        let mut out = Vec::with_capacity(self.speeds.len() * self.seeds.len());
        for (i, &v) in self.speeds.iter().enumerate() {
            let t = self.step_time.step_time_s(v).map_err(at(v))?;
            for &seed in &self.seeds {
                let index = out.len();
                let mut base = self.base.clone();
                base.settings.target_speed_m_per_s = v;
                base.seed = seed;
                let search = StagedSpec::walk(base, t, self.budgets).map_err(at(v))?;
                let equivalent_command = equivalent_command(&search, t, self.budgets);
                let mut search = search;
                search.base.command =
                    format!("metab walk sweep, task {index}: {equivalent_command}");
                let depends_on = deps[i]
                    .map(|j| {
                        (0..self.seeds.len())
                            .map(|s| j * self.seeds.len() + s)
                            .collect()
                    })
                    .unwrap_or_default();
                out.push(TaskSpec {
                    index,
                    speed_m_per_s: v,
                    seed,
                    step_time_s: t,
                    search,
                    equivalent_command,
                    depends_on,
                });
            }
        }
        Ok(out)
    }

    /// For each speed (by index), the speed index whose tasks it warm-starts from.
    fn dependencies(&self) -> Vec<Option<usize>> {
        let n = self.speeds.len();
        if self.warm_start == WarmStart::Off || n == 0 {
            return vec![None; n];
        }
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| self.speeds[a].total_cmp(&self.speeds[b]));
        let anchor = (0..n)
            .min_by(|&a, &b| {
                let d = |k: usize| (self.speeds[order[k]] - WARM_ANCHOR_M_PER_S).abs();
                d(a).total_cmp(&d(b))
            })
            .unwrap_or(0);
        let mut deps = vec![None; n];
        for k in 0..n {
            deps[order[k]] = match k.cmp(&anchor) {
                std::cmp::Ordering::Equal => None,
                std::cmp::Ordering::Greater => Some(order[k - 1]),
                std::cmp::Ordering::Less => Some(order[k + 1]),
            };
        }
        deps
    }
}

/// The `metab walk search` command of a task's search (settings as `--settings`).
fn equivalent_command(search: &StagedSpec, t: f64, budgets: [u64; 3]) -> String {
    let spec = &search.base;
    let mut c = format!(
        "metab walk search --speed {} --step-time {t} --seed {} --budgets {},{},{} --settings SETTINGS",
        spec.settings.target_speed_m_per_s, spec.seed, budgets[0], budgets[1], budgets[2]
    );
    if let Some(m) = &spec.model.mjcf {
        c += &format!(" --model {}", m.display());
    }
    match &spec.model.muscles {
        Some(m) => c += &format!(" --muscles {}", m.display()),
        None => c += " --muscles shipped",
    }
    if spec.popsize.is_some() {
        c += " (with the sweep's --popsize: not a walk search option)";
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
    prepare_with_progress(dir, plan, &mut |_, _| {})
}

/// [`prepare`], calling `progress(written, total)` after each task folder.
///
/// # Errors
/// As [`prepare`].
pub fn prepare_with_progress(
    dir: &Path,
    plan: &SweepPlan,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Vec<TaskSpec>, SweepError> {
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
    // The plan is written first (issue #26, item 8): a folder stopped while its task
    // folders were written then holds the plan of its tasks, so a different sweep is
    // refused above instead of running the stale tasks of the first.
    if !plan_path.exists() {
        write_json_atomic(&plan_path, plan)?;
    }
    let tasks = plan.tasks();
    let total = tasks.len();
    for (done, t) in tasks.iter().enumerate() {
        let d = task_dir(dir, t.index);
        std::fs::create_dir_all(&d).map_err(SweepError::io(&d))?;
        let p = d.join(TASK_FILE);
        // a task file that is not this task's (left by a folder written before the plan
        // came first, or damaged) is written again: only this plan's tasks run here
        match read_json_if_exists::<TaskSpec>(&p) {
            Ok(Some(old)) if old == *t => {}
            _ => write_json_atomic(&p, t)?,
        }
        progress(done + 1, total);
    }
    Ok(tasks)
}

/// Reads the plan of the sweep in `dir`.
///
/// # Errors
/// [`SweepError::NoSweep`]; an unreadable plan.
pub fn read_plan(dir: &Path) -> Result<SweepPlan, SweepError> {
    let plan: SweepPlan =
        read_json_if_exists(&dir.join(PLAN_FILE))?.ok_or_else(|| SweepError::NoSweep {
            dir: dir.to_owned(),
        })?;
    plan.try_tasks()?;
    Ok(plan)
}

fn describe_difference(old: &SweepPlan, new: &SweepPlan) -> String {
    if old.speeds != new.speeds {
        format!("speeds {:?}, not {:?}", old.speeds, new.speeds)
    } else if old.seeds != new.seeds {
        format!("{} seeds, not {}", old.seeds.len(), new.seeds.len())
    } else if old.budgets != new.budgets {
        format!("budgets {:?}, not {:?}", old.budgets, new.budgets)
    } else if old.step_time != new.step_time {
        // (the options' words, not Rust names: issue #26, item 13)
        let rule = |r: &StepTimeRule| match r {
            StepTimeRule::Human => "--cadence human".to_owned(),
            StepTimeRule::Fixed(t) => format!("--step-time {t}"),
        };
        format!(
            "step time {}, not {}",
            rule(&old.step_time),
            rule(&new.step_time)
        )
    } else if old.warm_start != new.warm_start {
        let warm = |w: &WarmStart| match w {
            WarmStart::Off => "--warm-start off",
            WarmStart::Neighbour => "--warm-start neighbour",
        };
        format!(
            "warm start {}, not {}",
            warm(&old.warm_start),
            warm(&new.warm_start)
        )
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

    fn plan(speeds: &str, warm: WarmStart) -> SweepPlan {
        use metab_optimise::driver::{Budget, SolverKind};
        let base = RunSpec::new(1.0, SolverKind::Cmaes, Budget::Evaluations(1), 1);
        SweepPlan::new(
            parse_speeds(speeds).unwrap(),
            1..=2,
            base,
            StepTimeRule::Human,
            [100, 100, 100],
            warm,
        )
        .unwrap()
    }

    #[test]
    fn tasks_carry_the_human_step_time() {
        let p = plan("0.8:1.6:0.4", WarmStart::Off);
        let t = p.tasks();
        assert_eq!(t.len(), 6);
        assert_eq!(t[2].speed_m_per_s, 1.2);
        assert_eq!(t[2].step_time_s, 0.579);
        assert_eq!(t[2].search.stages[2].step_duration_range_s, [0.579, 0.581]);
        assert_eq!(t[5].search.base.seed, 2);
        assert!(t[3]
            .equivalent_command
            .contains("--step-time 0.579 --seed 2"));
        assert!(t.iter().all(|t| t.depends_on.is_empty()));
        assert!(p.step_time_relation.contains("Umberger"));
    }

    #[test]
    fn warm_start_chains_outward_from_1_2() {
        // speeds given out of order: 1.6, 0.8, 1.0, 1.2, 1.4 (indices 0..5), 2 seeds each
        let p = plan("1.6,0.8,1.0,1.2,1.4", WarmStart::Neighbour);
        let deps: Vec<Vec<usize>> = p.tasks().iter().map(|t| t.depends_on.clone()).collect();
        // 1.2 (speed 3: tasks 6, 7) is the anchor
        assert!(deps[6].is_empty() && deps[7].is_empty());
        // 1.4 (speed 4) from 1.2; 1.6 (speed 0) from 1.4
        assert_eq!(deps[8], vec![6, 7]);
        assert_eq!(deps[0], vec![8, 9]);
        // 1.0 (speed 2) from 1.2; 0.8 (speed 1) from 1.0
        assert_eq!(deps[4], vec![6, 7]);
        assert_eq!(deps[2], vec![4, 5]);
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

    fn base() -> RunSpec {
        use metab_optimise::driver::{Budget, SolverKind};
        RunSpec::new(1.0, SolverKind::Cmaes, Budget::Evaluations(1), 1)
    }

    /// `--seeds` is capped as the speeds are, without overflow or allocation (issue #26,
    /// item 7: `--seeds 18446744073709551615` panicked, a million seeds wrote a million
    /// folders).
    #[test]
    fn seed_counts_are_capped() {
        let new = |seeds: std::ops::RangeInclusive<u64>, speeds: &str| {
            SweepPlan::new(
                parse_speeds(speeds).unwrap(),
                seeds,
                base(),
                StepTimeRule::Human,
                [100, 100, 100],
                WarmStart::Off,
            )
        };
        for seeds in [0..=u64::MAX, 1..=u64::MAX, 1..=1_000_000, 1..=MAX_SEEDS + 1] {
            let e = new(seeds.clone(), "1.2").unwrap_err().to_string();
            assert!(
                e.contains("--seeds") && e.contains("at most"),
                "{seeds:?}: {e}"
            );
        }
        assert_eq!(new(1..=MAX_SEEDS, "1.2").unwrap().seeds.len(), 1000);
        let e = new(1..=1000, "0.5:2.5:0.1").unwrap_err().to_string();
        assert!(e.contains("tasks: at most"), "{e}");
    }

    /// A folder whose task files were written by another sweep that stopped before its plan
    /// (the old order wrote the plan last) runs this sweep's tasks, not the stale ones; and
    /// the plan is now on disk before any task folder (issue #26, item 8).
    #[test]
    fn stale_task_files_without_a_plan_are_rewritten() {
        let dir = std::env::temp_dir().join(format!("sweep-stale-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let first = plan("0.8,1.2", WarmStart::Off);
        let second = plan("1.0,1.4", WarmStart::Off);
        for t in first.tasks() {
            let d = task_dir(&dir, t.index);
            std::fs::create_dir_all(&d).unwrap();
            write_json_atomic(&d.join(TASK_FILE), &t).unwrap();
        }
        let mut seen_plan = Vec::new();
        let tasks = prepare_with_progress(&dir, &second, &mut |_, _| {
            seen_plan.push(dir.join(PLAN_FILE).exists());
        })
        .unwrap();
        assert!(seen_plan.iter().all(|&b| b) && seen_plan.len() == 4);
        for t in &tasks {
            let on_disk: TaskSpec = read_json_if_exists(&task_dir(&dir, t.index).join(TASK_FILE))
                .unwrap()
                .unwrap();
            assert_eq!(on_disk, *t);
        }
        // and the first sweep is now refused there
        let e = prepare(&dir, &first).unwrap_err();
        assert!(matches!(e, SweepError::DifferentSweep { .. }), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A mismatch names the options as the user types them (issue #26, item 13: it said
    /// `step time Human, not Fixed(0.6)`).
    #[test]
    fn differences_are_in_the_options_words() {
        let a = plan("1.2", WarmStart::Off);
        let mut b = a.clone();
        b.step_time = StepTimeRule::Fixed(0.6);
        let d = describe_difference(&a, &b);
        assert_eq!(d, "step time --cadence human, not --step-time 0.6");
        let mut c = a.clone();
        c.warm_start = WarmStart::Neighbour;
        assert_eq!(
            describe_difference(&a, &c),
            "warm start --warm-start off, not --warm-start neighbour"
        );
    }
}
