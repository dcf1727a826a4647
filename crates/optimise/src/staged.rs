//! The staged walking search (`metab walk search`, each task of `metab walk sweep`,
//! `scripts/search-walk`): a list of fresh searches, each started from the previous
//! stage's best step, each in its own folder.
//!
//! The shipped 1.2 m/s gait came from three CMA-ES stages at a prescribed step time `T`
//! ([`StagedSpec::walk`]):
//! 1. `track_winter` (follow Winter's joint angles) with the step time in `[T, T + 0.12]`
//!    from the EMG-timed start, 40000 evaluations;
//! 2. `track_winter` at `[T, T + 0.002]`, σ₀ 0.1, from stage 1's best (its switching
//!    times scaled to the step time, [`RunSpec::start`]), 30000;
//! 3. minimum cost of transport at `[T, T + 0.002]`, σ₀ 0.03 ([`COT_STAGE_SIGMA0`]), from
//!    stage 2's best, 90000;
//! 4. (optional, [`StagedSpec::with_free_stage`]) cost of transport with the step time free
//!    in 0.40–0.70 s, σ₀ 0.05, 80000.
//!
//! Layout of the output folder `DIR`:
//! * `staged.json` ([`StagedSpec`]): a re-run with the same spec continues, another one is
//!   refused;
//! * `stage<k>/`: stage k's optimiser folder ([`crate::driver`]: `run.json`, `checkpoint/`,
//!   `progress.jsonl`, `best.json`, `summary.json`);
//! * `summary.json` ([`StagedSummary`]) once every stage finished; `best.json`, a copy of
//!   the last stage's.
//!
//! Resume: a stage whose `summary.json` says it was not interrupted is kept; one with a
//! checkpoint resumes from it; one that died before its first checkpoint starts again.
//! Stage k + 1 reads stage k's `best.json` from disk, so a resumed search and an
//! uninterrupted one start every stage from the same bits, and the result depends only on
//! the spec (settings, budgets, seed), never on thread counts or interruptions.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use metab_gait::{GaitModel, StepParams};
use serde::{Deserialize, Serialize};

use crate::driver::{read_json, run_search, Budget, Invocation, ProgressSink, RunSpec, RunSummary};
use crate::error::OptimiseError;
use crate::problem::Objective;

/// Version of `staged.json`'s layout.
pub const STAGED_VERSION: u32 = 1;
/// The spec file of a staged search.
pub const STAGED_FILE: &str = "staged.json";
/// Shortest and longest prescribed step time, s (as `scripts/search-walk` accepted).
pub const STEP_TIME_RANGE_S: [f64; 2] = [0.2, 1.5];
/// Room of stage 1's step time above `T`, s.
pub const TRACK_ROOM_S: f64 = 0.12;
/// Room of the held stages' step time above `T`, s.
pub const HELD_ROOM_S: f64 = 0.002;
/// Default stage budgets (evaluations) of [`StagedSpec::walk`].
pub const DEFAULT_BUDGETS: [u64; 3] = [40_000, 30_000, 90_000];
/// Default budget of the free-step-time stage.
pub const DEFAULT_FREE_BUDGET: u64 = 80_000;

/// One stage of a staged search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stage {
    /// What the clean-step cost minimises.
    pub objective: Objective,
    /// The step duration range, s.
    pub step_duration_range_s: [f64; 2],
    /// Initial step size (CMA-ES σ₀), unit-box units.
    pub sigma0: f64,
    /// Budget.
    pub budget: Budget,
}

/// A staged search: `base` (settings, solver, seed, model, the first stage's start) and
/// its stages. Each stage runs `base` with the stage's objective, step duration range,
/// σ₀ and budget; stage 1 starts from `base.init` (the EMG start when `None`), stage
/// k + 1 from stage k's best step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StagedSpec {
    /// [`STAGED_VERSION`].
    pub version: u32,
    /// What every stage shares.
    pub base: RunSpec,
    /// The stages, in order.
    pub stages: Vec<Stage>,
}

/// Rounds seconds to the millisecond (the script's `printf %.3f`).
pub fn round_ms(t: f64) -> f64 {
    (t * 1000.0).round() / 1000.0
}

/// Checks a prescribed step time.
///
/// # Errors
/// [`OptimiseError::InvalidConfig`] outside [`STEP_TIME_RANGE_S`] or not finite.
pub fn check_step_time(t: f64) -> Result<(), OptimiseError> {
    let [lo, hi] = STEP_TIME_RANGE_S;
    if t.is_finite() && (lo..=hi).contains(&t) {
        Ok(())
    } else {
        Err(OptimiseError::InvalidConfig(format!(
            "step time {t} s is outside {lo}-{hi} s"
        )))
    }
}

/// How a speed's step time is prescribed (`--cadence`, `--step-time`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepTimeRule {
    /// People's step time at speed `v` ([`human_step_time_s`]).
    Human,
    /// The same step time at every speed, s.
    Fixed(f64),
}

/// σ₀ of the cost-of-transport stage (3), unit-box units. 0.03: on the body with Riener &
/// Edrich's passive moments (`models/gait2d-re99.xml`) at T 0.55 s, seed 7, the stage with
/// σ₀ 0.1 never improved on its start in 75,619 evaluations (CoT stuck at 8.01: almost
/// every sample of the first generations fell, and CMA-ES settled elsewhere) while σ₀ 0.03
/// found the shipped gait (`models/walk-1.2.json`, seed 7: CoT 3.57). What other seeds
/// find with it is recorded in `models/walk-1.2-seeds` (run and re-derived by
/// `tests/seed_records.rs`). Until 2026-12-25 it was 0.1 (the gait shipped before then, on
/// `models/gait2d.xml`, was found with 0.1).
pub const COT_STAGE_SIGMA0: f64 = 0.03;

/// Step time of people at 1.3 m/s, s: preferred stride rate 54.3 strides/min (Umberger &
/// Martin 2007, J Exp Biol 210:3255, abstract; the trials' speed, 1.3 m/s, is from
/// memory), i.e. 108.6 steps/min. From `reference/human-gait/gait-temporal.json`,
/// `preferred_stride_rate`.
pub const HUMAN_STEP_TIME_AT_REF_S: f64 = 0.553;
/// The speed of [`HUMAN_STEP_TIME_AT_REF_S`], m/s.
pub const HUMAN_REF_SPEED_M_PER_S: f64 = 1.3;
/// Exponent of people's step length in speed, step length ∝ v^0.42, so step frequency
/// ∝ v^0.58 (Grieve 1968 as cited by Kuo 2001, J Biomech Eng 123:264; the exponent is
/// from memory of the literature, not verified). From `gait-temporal.json`,
/// `speed_frequency_scaling`.
pub const HUMAN_STEP_LENGTH_EXPONENT: f64 = 0.42;
/// The shipped 1.2 m/s gait's prescribed step time, s (`metab walk search`'s default;
/// [`SHIPPED_STEP_TIME_SOURCE`]).
pub const SHIPPED_STEP_TIME_S: f64 = 0.55;

/// Where the shipped 1.2 m/s gait's prescribed step time ([`SHIPPED_STEP_TIME_S`], `metab
/// walk search`'s default) comes from, in words (provenance and report).
pub const SHIPPED_STEP_TIME_SOURCE: &str = "prescribed from people's cadence: 105-112 \
steps/min, i.e. 0.54-0.57 s steps, at 1.2 m/s (reference/human-gait/gait-temporal.json, \
step_and_stride_at_natural_speed: Grieve & Gear 1966, Murray et al. 1966, Winter 1991, \
Fukuchi et al. 2018, from memory of the literature); the model's own cost of transport is \
lowest at 0.50 s over prescribed step times and a free search ends at 0.52 s";

/// The human cadence–speed relation in words (for plans and reports).
pub const HUMAN_CADENCE_RELATION: &str = "step time T(v) = 0.553 s x (v / 1.3 m/s)^-0.58, \
rounded to 1 ms: preferred stride rate 54.3 strides/min at 1.3 m/s (Umberger & Martin 2007, \
J Exp Biol 210:3255; speed from memory) and step frequency ~ v^0.58, step length ~ v^0.42 \
(Grieve 1968 via Kuo 2001, J Biomech Eng 123:264; exponent from memory, not verified); \
source file reference/human-gait/gait-temporal.json";

/// People's step time at `v` m/s, s, rounded to 1 ms ([`HUMAN_CADENCE_RELATION`]):
/// 0.579 s at 1.2 m/s, 0.733 s at 0.8, 0.490 s at 1.6.
pub fn human_step_time_s(v: f64) -> f64 {
    round_ms(
        HUMAN_STEP_TIME_AT_REF_S
            * (v / HUMAN_REF_SPEED_M_PER_S).powf(HUMAN_STEP_LENGTH_EXPONENT - 1.0),
    )
}

impl StepTimeRule {
    /// The step time at `v` m/s, s (rounded to 1 ms).
    ///
    /// # Errors
    /// A step time outside [`STEP_TIME_RANGE_S`].
    pub fn step_time_s(&self, v: f64) -> Result<f64, OptimiseError> {
        let t = match self {
            StepTimeRule::Human => human_step_time_s(v),
            StepTimeRule::Fixed(t) => round_ms(*t),
        };
        check_step_time(t).map_err(|e| OptimiseError::InvalidConfig(format!("at {v} m/s: {e}")))?;
        Ok(t)
    }

    /// The rule in words.
    pub fn describe(&self) -> String {
        match self {
            StepTimeRule::Human => format!("human cadence: {HUMAN_CADENCE_RELATION}"),
            StepTimeRule::Fixed(t) => format!("fixed step time {t} s at every speed (--step-time)"),
        }
    }
}

impl StagedSpec {
    /// The three stages of the shipped gait at step time `t` (rounded to 1 ms), with
    /// stage budgets `budgets` (evaluations); `base` gives everything else (its
    /// `sigma0`, `budget` and the settings' objective and step duration range are
    /// replaced per stage).
    ///
    /// # Errors
    /// A step time outside [`STEP_TIME_RANGE_S`], a zero budget.
    pub fn walk(base: RunSpec, t: f64, budgets: [u64; 3]) -> Result<Self, OptimiseError> {
        check_step_time(t)?;
        let t = round_ms(t);
        let held = [t, round_ms(t + HELD_ROOM_S)];
        let stages = vec![
            Stage {
                objective: Objective::TrackWinter,
                step_duration_range_s: [t, round_ms(t + TRACK_ROOM_S)],
                sigma0: 0.1,
                budget: Budget::Evaluations(budgets[0]),
            },
            Stage {
                objective: Objective::TrackWinter,
                step_duration_range_s: held,
                sigma0: 0.1,
                budget: Budget::Evaluations(budgets[1]),
            },
            Stage {
                objective: Objective::Cot,
                step_duration_range_s: held,
                sigma0: COT_STAGE_SIGMA0,
                budget: Budget::Evaluations(budgets[2]),
            },
        ];
        let spec = StagedSpec {
            version: STAGED_VERSION,
            base,
            stages,
        };
        spec.validate()?;
        Ok(spec)
    }

    /// The same search with a fourth stage: cost of transport with the step time free in
    /// 0.40–0.70 s, σ₀ 0.05 (`scripts/search-walk --free`).
    ///
    /// # Errors
    /// A zero budget.
    pub fn with_free_stage(mut self, budget: u64) -> Result<Self, OptimiseError> {
        self.stages.push(Stage {
            objective: Objective::Cot,
            step_duration_range_s: [0.40, 0.70],
            sigma0: 0.05,
            budget: Budget::Evaluations(budget),
        });
        self.validate()?;
        Ok(self)
    }

    /// The search of stage `k` (0-based) started from `init` (stage 0: `base.init`).
    pub fn stage_spec(&self, k: usize, init: Option<StepParams>) -> RunSpec {
        let st = &self.stages[k];
        let mut spec = self.base.clone();
        spec.settings.objective = st.objective;
        spec.settings.step_duration_range_s = st.step_duration_range_s;
        spec.sigma0 = st.sigma0;
        spec.budget = st.budget;
        if k > 0 {
            spec.init = init;
        }
        spec.command = format!(
            "{} (stage {} of {})",
            self.base.command,
            k + 1,
            self.stages.len()
        );
        spec
    }

    /// Checks every stage's search (settings, σ₀, budget) before anything is written.
    ///
    /// # Errors
    /// No stages, a stage the problem or the solver refuses.
    pub fn validate(&self) -> Result<(), OptimiseError> {
        if self.stages.is_empty() {
            return Err(OptimiseError::InvalidConfig(
                "a staged search needs at least one stage".into(),
            ));
        }
        for k in 0..self.stages.len() {
            let s = self.stage_spec(k, None);
            if let Budget::Evaluations(0) = s.budget {
                return Err(OptimiseError::InvalidConfig(format!(
                    "stage {}: a budget of 0 evaluations",
                    k + 1
                )));
            }
            s.validate()
                .and_then(|()| s.settings.validate())
                .map_err(|e| OptimiseError::InvalidConfig(format!("stage {}: {e}", k + 1)))?;
        }
        Ok(())
    }
}

/// What a finished staged search reports (`summary.json`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StagedSummary {
    /// Each stage's summary, in order.
    pub stages: Vec<RunSummary>,
    /// Wall-clock seconds of all stages (each accumulated across its resumes).
    pub wall_s: f64,
    /// Evaluations of all stages.
    pub evaluations: u64,
    /// Whether this call continued earlier work: kept a stage finished before or resumed
    /// one from its checkpoint.
    pub resumed: bool,
    /// The last stage's `best.json`.
    pub best_file: PathBuf,
}

impl StagedSummary {
    /// The last stage's summary (the search's result).
    pub fn last(&self) -> &RunSummary {
        // a StagedSpec has at least one stage
        &self.stages[self.stages.len() - 1]
    }
}

/// What one call of [`run_staged`] did to a stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StageEvent {
    /// Finished earlier: kept.
    Kept,
    /// Starting from scratch.
    Starting,
    /// Resuming from its checkpoint.
    Resuming,
}

/// The folder of stage `k` (0-based) of the staged search in `out`.
pub fn stage_dir(out: &Path, k: usize) -> PathBuf {
    out.join(format!("stage{}", k + 1))
}

fn stage_finished(dir: &Path) -> Result<Option<RunSummary>, OptimiseError> {
    let p = dir.join("summary.json");
    if !p.exists() {
        return Ok(None);
    }
    let s: RunSummary = read_json(&p)?;
    Ok((!s.interrupted).then_some(s))
}

/// Whether the stage in `run` can be resumed: its `run.json` and a complete checkpoint. A
/// checkpoint folder holding only a `.partial` file (a first save that failed, e.g. on a
/// full disk) is no checkpoint: the stage starts again (issue #26, item 9), as it does when
/// the folder is absent.
fn has_checkpoint(run: &Path) -> bool {
    run.join("run.json").exists()
        && crate::checkpoint::RunCheckpoint::complete_in(&run.join("checkpoint")).unwrap_or(false)
}

/// Runs (or continues) the staged search `spec` in `out`: finished stages are kept, an
/// unfinished one resumes from its checkpoint, the rest start from the previous best.
/// `threads` and `stop` are as in [`Invocation`]; `sink(k, event)` gives the progress
/// sink of stage `k` (0-based) and is told what happens to it.
///
/// Returns `Ok(None)` when a stage was interrupted (Ctrl-C, or `stop`): its checkpoint
/// stands and a re-run continues it.
///
/// # Errors
/// `out` holding another staged search, or a single search (its `run.json`); a stage's
/// error.
pub fn run_staged<S, F>(
    model: Arc<GaitModel>,
    spec: &StagedSpec,
    out: &Path,
    threads: Option<usize>,
    stop: Option<Arc<AtomicBool>>,
    mut sink: F,
) -> Result<Option<StagedSummary>, OptimiseError>
where
    S: ProgressSink + 'static,
    F: FnMut(usize, StageEvent) -> S,
{
    spec.validate()?;
    let spec_path = out.join(STAGED_FILE);
    if spec_path.exists() {
        let old: StagedSpec = read_json(&spec_path).map_err(|e| {
            OptimiseError::Checkpoint(format!(
                "{} is not a staged search this metab reads ({e}); choose another --out",
                spec_path.display()
            ))
        })?;
        if !same_search(&old, spec) {
            return Err(OptimiseError::Checkpoint(format!(
                "{} holds a different staged search ({}); re-run it with its own arguments or choose another --out",
                out.display(),
                spec_path.display()
            )));
        }
    } else {
        if out.join("run.json").exists() {
            return Err(OptimiseError::Checkpoint(format!(
                "{} holds a single search (run.json), not a staged one; choose another --out",
                out.display()
            )));
        }
        std::fs::create_dir_all(out).map_err(|source| OptimiseError::Io {
            path: out.display().to_string(),
            source,
        })?;
        write_json(&spec_path, spec)?;
    }
    let mut summaries = Vec::with_capacity(spec.stages.len());
    let mut resumed = false;
    for k in 0..spec.stages.len() {
        let dir = stage_dir(out, k);
        if let Some(s) = stage_finished(&dir)? {
            let _ = sink(k, StageEvent::Kept);
            resumed = true;
            summaries.push(s);
            continue;
        }
        let resume = has_checkpoint(&dir);
        if !resume && dir.join("run.json").exists() {
            // a start that died before its first checkpoint: start again
            std::fs::remove_dir_all(&dir).map_err(|source| OptimiseError::Io {
                path: dir.display().to_string(),
                source,
            })?;
        }
        let run = if resume {
            resumed = true;
            None
        } else {
            let init =
                if k == 0 {
                    None
                } else {
                    let p = stage_dir(out, k - 1).join("best.json");
                    Some(StepParams::from_path(&p).map_err(|e| {
                        OptimiseError::Problem(format!("stage {}'s best step: {e}", k))
                    })?)
                };
            Some(spec.stage_spec(k, init))
        };
        let s = sink(
            k,
            if resume {
                StageEvent::Resuming
            } else {
                StageEvent::Starting
            },
        );
        let inv = Invocation {
            out: dir.clone(),
            resume,
            threads,
            stop: stop.clone(),
        };
        let summary = match run_search(model.clone(), run, &inv, s) {
            Ok(s) if s.interrupted => return Ok(None),
            Ok(s) => s,
            Err(OptimiseError::Stopped) => return Ok(None),
            Err(e) => {
                return Err(match e {
                    OptimiseError::InvalidConfig(m) => {
                        OptimiseError::InvalidConfig(format!("stage {}: {m}", k + 1))
                    }
                    e => e,
                })
            }
        };
        summaries.push(summary);
    }
    let last = stage_dir(out, spec.stages.len() - 1).join("best.json");
    let best_file = out.join("best.json");
    std::fs::copy(&last, &best_file).map_err(|source| OptimiseError::Io {
        path: best_file.display().to_string(),
        source,
    })?;
    let summary = StagedSummary {
        wall_s: summaries.iter().map(|s| s.wall_s).sum(),
        evaluations: summaries.iter().map(|s| s.evaluations).sum(),
        stages: summaries,
        resumed,
        best_file,
    };
    write_json(&out.join("summary.json"), &summary)?;
    Ok(Some(summary))
}

/// Two specs define the same search (the command line that started it aside).
fn same_search(a: &StagedSpec, b: &StagedSpec) -> bool {
    let mut a = a.clone();
    a.base.command.clone_from(&b.base.command);
    a == *b
}

/// As the driver's, but atomic (temp file + rename): a staged search's own files are read
/// back to decide what to resume.
fn write_json<T: Serialize>(p: &Path, v: &T) -> Result<(), OptimiseError> {
    let text = serde_json::to_string_pretty(v)
        .map_err(|e| OptimiseError::Run(format!("serialising {}: {e}", p.display())))?;
    let tmp = p.with_extension("json.tmp");
    std::fs::write(&tmp, text + "\n")
        .and_then(|()| std::fs::rename(&tmp, p))
        .map_err(|source| OptimiseError::Io {
            path: p.display().to_string(),
            source,
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::driver::SolverKind;

    fn base() -> RunSpec {
        RunSpec::new(1.2, SolverKind::Cmaes, Budget::Evaluations(100), 7)
    }

    #[test]
    fn walk_stages_are_the_scripts() {
        let s = StagedSpec::walk(base(), 0.5, DEFAULT_BUDGETS).unwrap();
        assert_eq!(s.stages.len(), 3);
        assert_eq!(s.stages[0].objective, Objective::TrackWinter);
        assert_eq!(s.stages[0].step_duration_range_s, [0.5, 0.62]);
        assert_eq!(s.stages[1].step_duration_range_s, [0.5, 0.502]);
        assert_eq!(s.stages[2].objective, Objective::Cot);
        assert_eq!(s.stages[2].budget, Budget::Evaluations(90_000));
        // the values the script's settings files hold, parsed
        assert_eq!(
            s.stages[0].step_duration_range_s[1],
            "0.620".parse::<f64>().unwrap()
        );
        let free = s.with_free_stage(DEFAULT_FREE_BUDGET).unwrap();
        assert_eq!(free.stages[3].sigma0, 0.05);
        assert_eq!(free.stages[3].step_duration_range_s, [0.40, 0.70]);
    }

    #[test]
    fn human_step_times() {
        assert_eq!(human_step_time_s(1.3), 0.553);
        assert_eq!(human_step_time_s(1.2), 0.579);
        assert_eq!(human_step_time_s(0.8), 0.733);
        assert_eq!(human_step_time_s(1.6), 0.490);
        assert_eq!(StepTimeRule::Fixed(0.5).step_time_s(0.8).unwrap(), 0.5);
        assert!(StepTimeRule::Human.step_time_s(0.05).is_err());
    }

    #[test]
    fn bad_stages_are_refused() {
        assert!(StagedSpec::walk(base(), 0.1, DEFAULT_BUDGETS).is_err());
        assert!(StagedSpec::walk(base(), f64::NAN, DEFAULT_BUDGETS).is_err());
        let e = StagedSpec::walk(base(), 0.5, [1000, 0, 1000])
            .unwrap_err()
            .to_string();
        assert!(e.contains("stage 2"), "{e}");
        // a popsize larger than a stage's budget
        let mut b = base();
        b.popsize = Some(50);
        let e = StagedSpec::walk(b, 0.5, [1000, 40, 1000])
            .unwrap_err()
            .to_string();
        assert!(e.contains("stage 2") && e.contains("popsize"), "{e}");
    }

    #[test]
    fn stage_specs_replace_only_the_stage_fields() {
        let mut b = base();
        b.settings.fall_hip_height_m = 0.75;
        b.command = "x".into();
        let s = StagedSpec::walk(b, 0.55, [10, 20, 30]).unwrap();
        let k2 = s.stage_spec(2, None);
        assert_eq!(k2.settings.fall_hip_height_m, 0.75);
        assert_eq!(k2.settings.step_duration_range_s, [0.55, 0.552]);
        assert_eq!(k2.budget, Budget::Evaluations(30));
        assert_eq!(k2.command, "x (stage 3 of 3)");
        let mut other = s.clone();
        other.base.command = "y".into();
        assert!(same_search(&s, &other));
        other.base.seed = 8;
        assert!(!same_search(&s, &other));
    }
}
