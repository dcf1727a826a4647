//! `metab walk reflex optimise` as a function: a CMA-ES search of a reflex controller in
//! a run directory, with a checkpoint every generation, `--resume`, Ctrl-C, a progress
//! log and the best controller so far.
//!
//! Files in the run directory: `run.json` (what defines the run: [`ReflexRunSpec`]),
//! `checkpoint/` (argmin's, sealed with the SHA-256 of `run.json`'s spec),
//! `progress.jsonl` (one [`ReflexProgressLine`] per generation), `best.json` (the best
//! controller so far, rewritten atomically when it improves) and, at the end,
//! `summary.json` ([`ReflexRunSummary`]). The same spec and seed give the same result at
//! any thread count.

use std::path::Path;
use std::sync::Arc;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use argmin::core::checkpointing::CheckpointingFrequency;
use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{Error, Executor, State, KV};
use metab_gait::GaitModel;
use metab_reflex::ReflexController;
use serde::{Deserialize, Serialize};

use crate::checkpoint::RunCheckpoint;
use crate::cmaes::{CmaEs, CmaesConfig, CmaesState};
use crate::driver::{
    read_json, resave_if_interrupted, saved_at_interrupt, write_json, Invocation, RunLock,
};
use crate::error::OptimiseError;
use crate::reflex::{ReflexEvaluation, ReflexProblem, ReflexSettings};

/// What defines a reflex search (`run.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReflexRunSpec {
    /// Objective and evaluation.
    pub settings: ReflexSettings,
    /// The controller the search starts from (its gains and initial pose).
    pub start: ReflexController,
    /// Seed of CMA-ES.
    pub seed: u64,
    /// Budget: cost evaluations.
    pub max_evals: u64,
    /// Population size (default `4 + ⌊3 ln n⌋`).
    #[serde(default)]
    pub popsize: Option<usize>,
}

/// The run manifest.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Manifest {
    run_id: String,
    spec: ReflexRunSpec,
}

/// One line of `progress.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReflexProgressLine {
    /// Generation.
    pub generation: u64,
    /// Evaluations so far (across resumes).
    pub evaluations: u64,
    /// Wall-clock seconds of the search so far (across resumes).
    pub wall_s: f64,
    /// Best cost so far.
    pub best_cost: f64,
    /// Best cost of this generation.
    pub generation_best: f64,
    /// CMA-ES σ.
    pub sigma: Option<f64>,
}

/// What a finished or interrupted search reports (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReflexRunSummary {
    /// Run id.
    pub run_id: String,
    /// Seed.
    pub seed: u64,
    /// Why it ended.
    pub stop: String,
    /// Whether Ctrl-C ended it (resume with `--resume`).
    pub interrupted: bool,
    /// Evaluations, across resumes.
    pub evaluations: u64,
    /// Generations.
    pub generations: u64,
    /// Wall-clock seconds of the search, across resumes.
    pub wall_s: f64,
    /// Rayon threads of the last invocation.
    pub threads: usize,
    /// Best cost.
    pub best_cost: f64,
    /// The best controller's evaluation (terms, fall, steps).
    pub best: ReflexEvaluation,
}

/// What the caller (the CLI) is told while a search runs.
pub trait ReflexSink: Send {
    /// A generation finished.
    fn generation(&mut self, line: &ReflexProgressLine);
    /// A message.
    fn message(&mut self, text: &str);
}

struct Observer<S: ReflexSink> {
    problem: Arc<ReflexProblem>,
    sink: S,
    log: std::fs::File,
    out: std::path::PathBuf,
    best_cost: f64,
}

impl<S: ReflexSink> Observe<CmaesState> for Observer<S> {
    fn observe_iter(&mut self, state: &CmaesState, kv: &KV) -> Result<(), Error> {
        use std::io::Write;
        let line = ReflexProgressLine {
            generation: state.get_iter() + 1,
            evaluations: kv
                .get("evals")
                .and_then(|v| v.get_uint())
                .unwrap_or_default(),
            wall_s: kv
                .get("elapsed_s")
                .and_then(|v| v.get_float())
                .unwrap_or(f64::NAN),
            best_cost: state.get_best_cost(),
            generation_best: state.get_cost(),
            sigma: kv.get("sigma").and_then(|v| v.get_float()),
        };
        writeln!(self.log, "{}", serde_json::to_string(&line)?)?;
        if state.get_best_cost() < self.best_cost {
            self.best_cost = state.get_best_cost();
            if let Some(x) = state.get_best_param() {
                write_controller(&self.out.join("best.json"), &self.problem.decode(x)?)?;
            }
        }
        self.sink.generation(&line);
        Ok(())
    }
}

/// Writes a controller through a temporary file and a rename, so a killed run never
/// leaves half a file.
fn write_controller(path: &Path, c: &ReflexController) -> Result<(), OptimiseError> {
    let tmp = path.with_extension("json.partial");
    c.write(&tmp)
        .map_err(|e| OptimiseError::Run(format!("writing {}: {e}", tmp.display())))?;
    std::fs::rename(&tmp, path).map_err(|source| OptimiseError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Runs (or, with [`Invocation::resume`], resumes) a reflex search in `inv.out` (see the
/// module docs). `spec` is required for a new run; on resume it must equal the run's own
/// or be `None`.
///
/// # Errors
/// [`OptimiseError::Locked`] if another process writes there; [`OptimiseError::Checkpoint`]
/// for a run directory that holds another run or nothing to resume; problem and I/O
/// errors.
pub fn run_reflex_search<S: ReflexSink + 'static>(
    model: Arc<GaitModel>,
    spec: Option<ReflexRunSpec>,
    inv: &Invocation,
    mut sink: S,
) -> Result<ReflexRunSummary, OptimiseError> {
    let _lock = RunLock::acquire(&inv.out)?;
    let manifest_path = inv.out.join("run.json");
    let cp_dir = inv.out.join("checkpoint");
    let (manifest, checkpoint) = if inv.resume {
        let m: Manifest = read_json(&manifest_path)?;
        if spec.as_ref().is_some_and(|s| s != &m.spec) {
            return Err(OptimiseError::Checkpoint(format!(
                "--resume continues the run in {} as it was defined ({}); do not change its settings",
                inv.out.display(),
                manifest_path.display()
            )));
        }
        let cp = RunCheckpoint::resume(&cp_dir, CheckpointingFrequency::Always)?
            .bound_to(spec_sha256(&m.spec)?);
        (m, cp)
    } else {
        let spec = spec.ok_or_else(|| OptimiseError::InvalidConfig("no run given".into()))?;
        if manifest_path.exists() {
            return Err(OptimiseError::Checkpoint(format!(
                "{} already holds a run ({}); resume it with --resume or choose another --out",
                inv.out.display(),
                manifest_path.display()
            )));
        }
        let secs = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let run_id = format!("reflex-s{}-{secs}-{}", spec.seed, std::process::id());
        let cp = RunCheckpoint::fresh(&cp_dir, &run_id, CheckpointingFrequency::Always)?
            .bound_to(spec_sha256(&spec)?);
        let m = Manifest { run_id, spec };
        write_json(&manifest_path, &m)?;
        (m, cp)
    };
    let spec = &manifest.spec;
    let problem = Arc::new(ReflexProblem::new(
        model,
        spec.start.clone(),
        spec.settings.clone(),
    )?);
    crate::interrupt::install();
    crate::interrupt::reset();
    let threads = inv.threads.unwrap_or_else(rayon::current_num_threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| OptimiseError::InvalidConfig(format!("thread pool: {e}")))?;
    if inv.resume {
        crate::driver::repair_progress_log(&inv.out.join("progress.jsonl"))?;
    }
    let log_path = inv.out.join("progress.jsonl");
    let log = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .map_err(|source| OptimiseError::Io {
            path: log_path.display().to_string(),
            source,
        })?;
    sink.message(&format!(
        "{} reflex run {} in {} ({} parameters, {threads} threads)",
        if inv.resume { "resuming" } else { "starting" },
        manifest.run_id,
        inv.out.display(),
        problem.parameters().len(),
    ));
    let (solver, state): (CmaEs, CmaesState) = if inv.resume {
        checkpoint.load_for_resume()?
    } else {
        let cfg = CmaesConfig {
            initial_std: Some(problem.initial_std()),
            bounds: Some(problem.bounds()?),
            popsize: spec.popsize,
            seed: spec.seed,
            max_evals: Some(spec.max_evals),
            tol_stagnation: Some(300),
            ..CmaesConfig::default()
        };
        (CmaEs::new(problem.start(), cfg)?, CmaesState::new())
    };
    let observer = Observer {
        problem: problem.clone(),
        sink,
        log,
        out: inv.out.clone(),
        best_cost: state.get_best_cost(),
    };
    let started = Instant::now();
    let cp = checkpoint.clone();
    let res = pool.install(|| {
        Executor::new(SharedProblem(problem.clone()), solver)
            .configure(|_| state)
            .checkpointing(cp)
            .ctrlc(true)
            .add_observer(observer, ObserverMode::Always)
            .run()
    });
    let (best_x, best_cost, evaluations, generations, wall_s, stop, interrupted) = match res {
        Ok(res) => {
            let interrupted = resave_if_interrupted(&checkpoint, &res.solver, &res.state)?;
            let stop = match res.solver.stop_reason() {
                Some(s) if !interrupted => s.describe().to_string(),
                _ => res
                    .state
                    .get_termination_reason()
                    .map_or("unknown".into(), |r| r.text().to_string()),
            };
            (
                res.state.get_best_param().cloned(),
                res.state.get_best_cost(),
                res.solver.evaluations(),
                res.solver.generation(),
                res.solver.elapsed_s(),
                stop,
                interrupted,
            )
        }
        Err(_) if crate::interrupt::requested() => {
            let (solver, state): (CmaEs, CmaesState) = saved_at_interrupt(&checkpoint, &inv.out)?;
            (
                state.get_best_param().cloned(),
                state.get_best_cost(),
                solver.evaluations(),
                solver.generation(),
                solver.elapsed_s(),
                crate::interrupt::MESSAGE.to_string(),
                true,
            )
        }
        Err(e) => return Err(OptimiseError::Run(format!("{e:#}"))),
    };
    let _ = started;
    let best_x = best_x.ok_or_else(|| OptimiseError::Run("no evaluation finished".into()))?;
    let best_controller = problem.decode(&best_x)?;
    write_controller(&inv.out.join("best.json"), &best_controller)?;
    let summary = ReflexRunSummary {
        run_id: manifest.run_id.clone(),
        seed: spec.seed,
        stop,
        interrupted,
        evaluations,
        generations,
        wall_s,
        threads,
        best_cost,
        best: problem.evaluate_controller(&best_controller),
    };
    write_json(&inv.out.join("summary.json"), &summary)?;
    Ok(summary)
}

/// The problem behind an `Arc`, so the observer can decode the best point too.
struct SharedProblem(Arc<ReflexProblem>);

impl argmin::core::CostFunction for SharedProblem {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        self.0.cost(x)
    }

    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + Sync,
    {
        self.0.bulk_cost(params)
    }
}

fn spec_sha256(spec: &ReflexRunSpec) -> Result<String, OptimiseError> {
    let json = serde_json::to_string(spec)
        .map_err(|e| OptimiseError::Run(format!("serialising the run's settings: {e}")))?;
    Ok(crate::checkpoint::sha256_hex(json.as_bytes()))
}

/// Reads a run's spec (`run.json`) from its directory.
///
/// # Errors
/// [`OptimiseError::Io`] / [`OptimiseError::Checkpoint`] if it is missing or unreadable.
pub fn read_run_spec(out: &Path) -> Result<ReflexRunSpec, OptimiseError> {
    let m: Manifest = read_json(&out.join("run.json"))?;
    Ok(m.spec)
}
