//! `metab walk optimise` as a library function: a walking search into an output directory,
//! with per-run checkpoints, resume, progress, and the result files.
//!
//! Files in the output directory:
//! * `run.json` — the run manifest (run id, settings, solver, budget, seed, model files,
//!   command);
//! * `checkpoint/<run-id>.arg` — the checkpoint (argmin solver and state, sealed to the run:
//!   run id, settings hash, checksum), saved every generation;
//! * `lock` — held (flock) while an optimiser writes here;
//! * `progress.jsonl` — one JSON line per generation;
//! * `best.json` — the best step parameters (a file `metab walk simulate` accepts);
//! * `summary.json` — the numbers of the best step and of the run.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use argmin::core::checkpointing::{Checkpoint, CheckpointingFrequency};
use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{Error, Executor, State, TerminationReason, KV};
use metab_gait::{GaitModel, StepParams};
use serde::{Deserialize, Serialize};

use crate::bounds::BoxTransform;
use crate::checkpoint::{ClearTermination, RunCheckpoint};
use crate::cmaes::{CmaEs, CmaesConfig, CmaesState};
use crate::error::OptimiseError;
use crate::problem::{winter_correlation, Evaluation, StepSummary, WalkProblem, WalkSettings};
use crate::pso::{seeded_swarm, Pso, PsoState};

/// Which solver runs the search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverKind {
    /// CMA-ES ([`CmaEs`]).
    Cmaes,
    /// argmin's particle swarm, seeded around the start.
    Pso,
}

impl std::str::FromStr for SolverKind {
    type Err = OptimiseError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "cmaes" => Ok(SolverKind::Cmaes),
            "pso" => Ok(SolverKind::Pso),
            o => Err(OptimiseError::InvalidConfig(format!(
                "unknown solver {o:?} (cmaes or pso)"
            ))),
        }
    }
}

/// How long the search may run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Budget {
    /// Cost evaluations.
    Evaluations(u64),
    /// Wall-clock seconds (accumulated across resumes).
    Seconds(f64),
}

impl std::str::FromStr for Budget {
    type Err = OptimiseError;
    /// `"20000"` (evaluations), `"10m"` (minutes), `"90s"` (seconds).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || {
            OptimiseError::InvalidConfig(format!(
                "budget {s:?}: expected evaluations (\"20000\"), minutes (\"10m\") or seconds (\"90s\")"
            ))
        };
        let s = s.trim();
        let secs = if let Some(m) = s.strip_suffix('m') {
            Some(m.trim().parse::<f64>().map_err(|_| bad())? * 60.0)
        } else if let Some(x) = s.strip_suffix('s') {
            Some(x.trim().parse::<f64>().map_err(|_| bad())?)
        } else {
            None
        };
        match secs {
            Some(v) if v.is_finite() && v > 0.0 => Ok(Budget::Seconds(v)),
            Some(_) => Err(bad()),
            None => match s.parse::<u64>() {
                Ok(n) if n > 0 => Ok(Budget::Evaluations(n)),
                _ => Err(bad()),
            },
        }
    }
}

/// The largest [`RunSpec::sigma0`]: 10 unit boxes (more only clips every sample to the
/// box's faces).
pub const MAX_SIGMA0: f64 = 10.0;
/// The largest [`RunSpec::popsize`] (the walking problem's default is 18).
pub const MAX_POPSIZE: usize = 10_000;

/// Everything that defines a walking search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Problem settings (target speed etc.).
    pub settings: WalkSettings,
    /// Solver.
    pub solver: SolverKind,
    /// Budget.
    pub budget: Budget,
    /// Seed.
    pub seed: u64,
    /// Initial step size (CMA-ES σ₀; PSO swarm spread), unit-box units. Default 0.1.
    pub sigma0: f64,
    /// Population size (CMA-ES λ, PSO particles); `None` = CMA-ES default.
    pub popsize: Option<usize>,
    /// CMA-ES generations run as separable CMA-ES before the full covariance (see
    /// [`CmaesConfig::diagonal_generations`]). Default `u64::MAX`: separable throughout
    /// (measured on the walking problem at 57k evaluations: cost 4.99 separable
    /// throughout vs 5.28 with 2000 separable generations then full covariance; n = 129
    /// is too large for the full covariance to learn within a 10-minute budget).
    pub diagonal_generations: u64,
    /// CMA-ES IPOP restarts with twice the population when a run stops by itself before
    /// the budget is used ([`CmaesConfig::restarts`]). Default 0.
    #[serde(default)]
    pub restarts: u32,
    /// Step duration of the EMG start, s. Default 0.55.
    pub start_step_s: f64,
    /// EMG start amplitudes `[low, high]`. Default [0.05, 0.35].
    pub start_amplitudes: [f64; 2],
    /// Start from these step parameters instead of the EMG start (`--init`, like SCONE's
    /// `init_file`): e.g. the best step of a Winter-tracking run. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub init: Option<StepParams>,
    /// The model files the search runs on (`--model`, `--muscles`); a resumed run reloads
    /// them. Default (runs written before the field existed): the shipped
    /// `models/gait2d.xml` and muscles.
    #[serde(default)]
    pub model: ModelFiles,
    /// The command line that started the run (for the result files).
    pub command: String,
}

/// The model files of a run, as recorded in `run.json`. The caller loads the model from
/// them (the driver takes a loaded [`GaitModel`]) and fills in the hashes, so a resume can
/// refuse files that changed since the run started.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFiles {
    /// The MJCF (absolute path); `None` = the shipped `models/gait2d.xml`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mjcf: Option<PathBuf>,
    /// The muscle parameter file (absolute path); `None` = the shipped muscles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub muscles: Option<PathBuf>,
    /// SHA-256 (hex) of the MJCF when the run started; `None` = not recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mjcf_sha256: Option<String>,
    /// SHA-256 (hex) of the muscle parameters (the built-in text when shipped) when the run
    /// started; `None` = not recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub muscles_sha256: Option<String>,
}

impl RunSpec {
    /// Defaults for a target speed, solver, budget and seed.
    pub fn new(speed: f64, solver: SolverKind, budget: Budget, seed: u64) -> Self {
        RunSpec {
            settings: WalkSettings {
                target_speed_m_per_s: speed,
                ..WalkSettings::default()
            },
            solver,
            budget,
            seed,
            sigma0: 0.1,
            popsize: None,
            diagonal_generations: u64::MAX,
            restarts: 0,
            start_step_s: 0.55,
            start_amplitudes: [0.05, 0.35],
            init: None,
            model: ModelFiles::default(),
            command: String::new(),
        }
    }

    /// Checks the solver settings before any file is written or argmin sees them
    /// (issue #17, item 2: `--solver pso --sigma0 1e308` panicked inside argmin):
    /// `sigma0` in `(0, MAX_SIGMA0]`, `popsize` in `[2, MAX_POPSIZE]` and, with an
    /// evaluation budget, at most the budget (one generation must fit in it), a time budget
    /// finite and > 0.
    ///
    /// # Errors
    /// [`OptimiseError::InvalidConfig`] naming the setting.
    pub fn validate(&self) -> Result<(), OptimiseError> {
        if !(self.sigma0.is_finite() && self.sigma0 > 0.0 && self.sigma0 <= MAX_SIGMA0) {
            return Err(OptimiseError::InvalidConfig(format!(
                "sigma0 must be > 0 and <= {MAX_SIGMA0} (unit-box units: 1 spans each \
                 parameter's whole range), got {}",
                self.sigma0
            )));
        }
        if let Some(p) = self.popsize {
            if !(2..=MAX_POPSIZE).contains(&p) {
                return Err(OptimiseError::InvalidConfig(format!(
                    "popsize must be 2 to {MAX_POPSIZE}, got {p}"
                )));
            }
            if let Budget::Evaluations(n) = self.budget {
                if p as u64 > n {
                    return Err(OptimiseError::InvalidConfig(format!(
                        "popsize {p} does not fit the budget of {n} evaluations (one \
                         generation evaluates popsize steps): raise --budget or lower --popsize"
                    )));
                }
            }
        }
        if let Budget::Seconds(s) = self.budget {
            if !(s.is_finite() && s > 0.0) {
                return Err(OptimiseError::InvalidConfig(format!(
                    "a time budget must be finite and > 0 s, got {s}"
                )));
            }
        }
        Ok(())
    }

    /// The starting point in the unit box: [`init`](Self::init) if given, else the EMG
    /// start. An `init` step whose duration lies outside `step_duration_range_s` starts at
    /// the nearer end of the range, its switching times scaled with it
    /// ([`StepParams::with_step_duration`]), as the EMG start does.
    ///
    /// # Errors
    /// An `init` step otherwise outside the problem's ranges (e.g. its initial state), or
    /// bad EMG start values.
    pub fn start(&self, problem: &WalkProblem) -> Result<Vec<f64>, OptimiseError> {
        match &self.init {
            Some(p) => {
                let [lo, hi] = self.settings.step_duration_range_s;
                let t = p.step_duration_s.clamp(lo.min(hi), hi.max(lo));
                let fitted;
                let p = if t == p.step_duration_s {
                    p
                } else {
                    fitted = p.with_step_duration(t);
                    &fitted
                };
                problem.encode(p).map_err(|e| {
                    OptimiseError::InvalidConfig(format!(
                    "the initial step (--init) does not fit this problem's ranges (--settings): {e}"
                ))
                })
            }
            None => problem.emg_start(
                self.start_step_s,
                self.start_amplitudes[0],
                self.start_amplitudes[1],
            ),
        }
    }
}

/// The run manifest (`run.json`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Manifest {
    /// Run id (names the checkpoint).
    pub run_id: String,
    /// The run's definition.
    pub spec: RunSpec,
}

/// One line of `progress.jsonl`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ProgressLine {
    /// Generation (iteration).
    pub generation: u64,
    /// Evaluations so far.
    pub evaluations: u64,
    /// Wall-clock seconds since this process started the run.
    pub wall_s: f64,
    /// Best cost so far.
    pub best_cost: f64,
    /// Best cost in this generation.
    pub generation_best: f64,
    /// CMA-ES σ (absent for PSO).
    pub sigma: Option<f64>,
    /// Numbers of the best step so far, as of the last refresh (every 10th generation).
    pub best: Option<StepSummary>,
}

/// What a finished (or interrupted) run reports.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunSummary {
    /// Run id.
    pub run_id: String,
    /// The command line.
    pub command: String,
    /// Solver.
    pub solver: SolverKind,
    /// Seed.
    pub seed: u64,
    /// Budget.
    pub budget: Budget,
    /// Why the run ended.
    pub stop: String,
    /// Whether it was interrupted (Ctrl-C); resume with `--resume`.
    pub interrupted: bool,
    /// Evaluations (across resumes, CMA-ES; this process, PSO).
    pub evaluations: u64,
    /// Generations.
    pub generations: u64,
    /// Wall-clock seconds of the search (CMA-ES: accumulated across resumes).
    pub wall_s: f64,
    /// Rayon threads used.
    pub threads: usize,
    /// 1-minute load average at the start and end (Linux), to judge the timing.
    pub load_average: [Option<f64>; 2],
    /// Best cost.
    pub best_cost: f64,
    /// Evaluation of the best parameters (cost tier, terms, step numbers).
    pub best: Evaluation,
    /// Correlation of the hip, knee, ankle angles with Winter's normal gait.
    pub winter_correlation_hip_knee_ankle: Option<[f64; 3]>,
    /// Whether the best step meets the targets (speed ±0.05, 4.0–4.6 W/kg, clean).
    pub meets_targets: bool,
}

/// Writes to stdout/progress: what a caller (the CLI) wants to see.
pub trait ProgressSink: Send {
    /// A generation finished.
    fn generation(&mut self, line: &ProgressLine);
    /// A message.
    fn message(&mut self, text: &str);
}

/// Ignores everything.
pub struct Quiet;
impl ProgressSink for Quiet {
    fn generation(&mut self, _: &ProgressLine) {}
    fn message(&mut self, _: &str) {}
}

struct Observer<S: ProgressSink> {
    problem: WalkProblem,
    sink: S,
    log: std::fs::File,
    start: Instant,
    best_cost: f64,
    best_summary: Option<StepSummary>,
    evals_base: u64,
    popsize: u64,
    /// CMA-ES restarts already reported.
    restarts_seen: u64,
    /// The caller's stop flag ([`Invocation::stop`]).
    stop: Option<Arc<AtomicBool>>,
}

impl<S: ProgressSink> Observer<S> {
    fn record(
        &mut self,
        generation: u64,
        evaluations: u64,
        best_cost: f64,
        best: Option<&Vec<f64>>,
        gen_best: f64,
        sigma: Option<f64>,
    ) -> Result<(), Error> {
        // Checked before anything of this generation is recorded: the executor saves the
        // generation's checkpoint only after its observers, so a stop here keeps the
        // previous generation's, and a resume redoes this one exactly.
        if self.stop.as_ref().is_some_and(|s| s.load(Ordering::SeqCst)) {
            return Err(Error::msg(STOPPED));
        }
        // Re-simulating the best for its numbers runs in the solver thread while the
        // workers wait: at most every 10th generation (and whenever none is known yet).
        let due = generation.is_multiple_of(10) || self.best_summary.is_none();
        if due && (best_cost < self.best_cost || self.best_summary.is_none()) {
            if let Some(b) = best {
                self.best_summary = self.problem.evaluate(b).summary;
            }
            self.best_cost = best_cost;
        }
        let line = ProgressLine {
            generation,
            evaluations,
            wall_s: self.start.elapsed().as_secs_f64(),
            best_cost,
            generation_best: gen_best,
            sigma,
            best: self.best_summary.clone(),
        };
        serde_json::to_writer(&mut self.log, &line)?;
        self.log.write_all(b"\n")?;
        self.sink.generation(&line);
        Ok(())
    }
}

impl<S: ProgressSink> Observe<CmaesState> for Observer<S> {
    fn observe_iter(&mut self, state: &CmaesState, kv: &KV) -> Result<(), Error> {
        let evals = kv
            .get("evals")
            .and_then(|v| v.get_uint())
            .unwrap_or_default();
        let sigma = kv.get("sigma").and_then(|v| v.get_float());
        let restarts = kv
            .get("restarts")
            .and_then(|v| v.get_uint())
            .unwrap_or_default();
        if restarts > self.restarts_seen {
            self.restarts_seen = restarts;
            let lambda = kv.get("popsize").and_then(|v| v.get_uint()).unwrap_or(0);
            self.sink.message(&format!(
                "IPOP restart {restarts} after {evals} evaluations: from the start point again with population {lambda} (best so far {:.4})",
                state.get_best_cost()
            ));
        }
        self.record(
            state.get_iter() + 1,
            evals,
            state.get_best_cost(),
            state.get_best_param(),
            state.get_cost(),
            sigma,
        )
    }
}

impl<S: ProgressSink> Observe<PsoState> for Observer<S> {
    fn observe_iter(&mut self, state: &PsoState, _kv: &KV) -> Result<(), Error> {
        let it = state.get_iter() + 1;
        let best = state.get_best_param().map(|p| p.position.clone());
        self.record(
            it,
            self.evals_base + it * self.popsize,
            state.get_best_cost(),
            best.as_ref(),
            state.get_cost(),
            None,
        )
    }
}

/// Options of one invocation that do not define the run (may differ on resume).
#[derive(Clone, Debug)]
pub struct Invocation {
    /// Output directory.
    pub out: PathBuf,
    /// Resume the run in `out` instead of starting one.
    pub resume: bool,
    /// Rayon threads (`None` = all cores).
    pub threads: Option<usize>,
    /// A stop flag of the caller's (`None`: argmin's own Ctrl-C handler stops the run).
    /// With one, argmin installs no handler; once the flag is set the run stops at the end
    /// of the current generation with [`OptimiseError::Stopped`], leaving the checkpoint of
    /// the last finished generation, so a resume continues exactly where it would have
    /// gone on. For callers running several searches in one process (`metab walk sweep`),
    /// where argmin's handler would reach only the first.
    pub stop: Option<Arc<AtomicBool>>,
}

/// An exclusive lock on an output directory (its `lock` file, `flock`ed through
/// [`std::fs::File::try_lock`]), held while a search writes there: a second optimiser into
/// the same `--out` is refused at once (issue #17, item 6: two at the same instant both
/// ran and interleaved their files). The operating system releases it when the process
/// ends, however it ends (kill -9 included), so a stale lock cannot block a resume.
#[derive(Debug)]
pub struct RunLock {
    _file: std::fs::File,
}

impl RunLock {
    /// The lock file's name inside the output directory.
    pub const FILE: &'static str = "lock";

    /// Creates `out` if needed and takes its lock.
    ///
    /// # Errors
    /// [`OptimiseError::Locked`] if another process holds it (naming its pid when known);
    /// [`OptimiseError::Io`] if the directory or lock file cannot be created.
    pub fn acquire(out: &Path) -> Result<RunLock, OptimiseError> {
        let path = out.join(Self::FILE);
        let io = |source| OptimiseError::Io {
            path: path.display().to_string(),
            source,
        };
        std::fs::create_dir_all(out).map_err(|source| OptimiseError::Io {
            path: out.display().to_string(),
            source,
        })?;
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let holder = std::fs::read_to_string(&path)
                    .ok()
                    .and_then(|t| t.trim().parse::<u32>().ok())
                    .map_or_else(String::new, |pid| format!(" (pid {pid})"));
                return Err(OptimiseError::Locked {
                    dir: out.display().to_string(),
                    holder,
                });
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
        }
        // the holder's pid, for the message of the one refused
        file.set_len(0).map_err(io)?;
        writeln!(file, "{}", std::process::id()).map_err(io)?;
        Ok(RunLock { _file: file })
    }
}

/// Run (or resume) a walking search. On Ctrl-C the run stops after the current
/// generation, keeps its checkpoint and writes its best so far; `interrupted` is then set.
/// Takes the output directory's [`RunLock`] for the run; a caller that writes there
/// itself before the run takes the lock first and calls [`run_search_locked`].
pub fn run_search<S: ProgressSink + 'static>(
    model: Arc<GaitModel>,
    spec: Option<RunSpec>,
    inv: &Invocation,
    sink: S,
) -> Result<RunSummary, OptimiseError> {
    let lock = RunLock::acquire(&inv.out)?;
    run_search_locked(model, spec, inv, sink, &lock)
}

/// [`run_search`] with the output directory's lock already held by the caller.
pub fn run_search_locked<S: ProgressSink + 'static>(
    model: Arc<GaitModel>,
    spec: Option<RunSpec>,
    inv: &Invocation,
    mut sink: S,
    _lock: &RunLock,
) -> Result<RunSummary, OptimiseError> {
    if let Some(spec) = &spec {
        spec.validate()?;
    }
    let cp_dir = inv.out.join("checkpoint");
    let manifest_path = inv.out.join("run.json");
    let (manifest, checkpoint) = if inv.resume {
        let m: Manifest = read_json(&manifest_path)?;
        if let Some(s) = &spec {
            if s != &m.spec {
                return Err(OptimiseError::Checkpoint(format!(
                    "--resume continues the run in {} as it was defined ({}); do not change its settings",
                    inv.out.display(),
                    manifest_path.display()
                )));
            }
        }
        let cp = RunCheckpoint::resume(&cp_dir, CheckpointingFrequency::Always)?
            .bound_to(settings_sha256(&m.spec)?);
        if cp.run_id() != m.run_id {
            return Err(OptimiseError::Checkpoint(format!(
                "checkpoint {} does not belong to run {}",
                cp.path().display(),
                m.run_id
            )));
        }
        (m, cp)
    } else {
        let spec = spec.ok_or_else(|| OptimiseError::InvalidConfig("no run given".into()))?;
        let run_id = new_run_id(&spec);
        let cp = RunCheckpoint::fresh(&cp_dir, &run_id, CheckpointingFrequency::Always)?
            .bound_to(settings_sha256(&spec)?);
        if manifest_path.exists() {
            return Err(OptimiseError::Checkpoint(format!(
                "{} already holds a run ({}); resume it with --resume or choose another --out",
                inv.out.display(),
                manifest_path.display()
            )));
        }
        std::fs::create_dir_all(&inv.out).map_err(|source| OptimiseError::Io {
            path: inv.out.display().to_string(),
            source,
        })?;
        let m = Manifest { run_id, spec };
        write_json(&manifest_path, &m)?;
        (m, cp)
    };
    let spec = &manifest.spec;
    // a resumed run.json may have been edited
    spec.validate()?;
    crate::interrupt::install();
    crate::interrupt::reset();
    let problem = WalkProblem::new(model, spec.settings.clone())?;
    let threads = inv.threads.unwrap_or_else(rayon::current_num_threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| OptimiseError::InvalidConfig(format!("thread pool: {e}")))?;
    if inv.resume {
        // a run killed while writing leaves half a line (issue #17, item 7)
        let dropped = repair_progress_log(&inv.out.join("progress.jsonl"))?;
        if dropped > 0 {
            sink.message(&format!(
                "progress.jsonl ended in a half-written line ({dropped} bytes, from a killed run): removed"
            ));
        }
    }
    let log = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(inv.out.join("progress.jsonl"))
        .map_err(|source| OptimiseError::Io {
            path: inv.out.join("progress.jsonl").display().to_string(),
            source,
        })?;
    let load0 = load_average();
    sink.message(&format!(
        "{} run {} in {} ({} threads, load {:.2})",
        if inv.resume { "resuming" } else { "starting" },
        manifest.run_id,
        inv.out.display(),
        threads,
        load0.unwrap_or(f64::NAN)
    ));
    let x0 = spec.start(&problem)?;
    let start = Instant::now();
    let observer = Observer {
        problem: problem.clone(),
        sink,
        log,
        start,
        best_cost: f64::INFINITY,
        best_summary: None,
        evals_base: 0,
        popsize: 0,
        restarts_seen: 0,
        stop: inv.stop.clone(),
    };
    let handle_ctrlc = inv.stop.is_none();
    let stopped = || inv.stop.as_ref().is_some_and(|s| s.load(Ordering::SeqCst));
    let run_err = |e: Error| {
        if stopped() && e.to_string() == STOPPED {
            OptimiseError::Stopped
        } else {
            OptimiseError::Run(format!("{e:#}"))
        }
    };

    let (best_x, best_cost, evaluations, generations, wall_s, reason, interrupted) = match spec
        .solver
    {
        SolverKind::Cmaes => {
            let (solver, state): (CmaEs, CmaesState) = if inv.resume {
                checkpoint.load_for_resume()?
            } else {
                let cfg = CmaesConfig {
                    sigma0: spec.sigma0,
                    popsize: spec.popsize,
                    seed: spec.seed,
                    bounds: Some(BoxTransform::unit(problem.dim())),
                    max_evals: match spec.budget {
                        Budget::Evaluations(n) => Some(n),
                        Budget::Seconds(_) => None,
                    },
                    wall_budget_s: match spec.budget {
                        Budget::Seconds(s) => Some(s),
                        Budget::Evaluations(_) => None,
                    },
                    // Rugged landscape: stop on ~300 generations without median progress
                    // rather than pycma's n-scaled default (≈ 8000 generations at n = 122).
                    tol_stagnation: Some(300),
                    diagonal_generations: spec.diagonal_generations,
                    restarts: spec.restarts,
                    ..CmaesConfig::default()
                };
                (CmaEs::new(x0, cfg)?, CmaesState::new())
            };
            let mut observer = observer;
            observer.restarts_seen = u64::from(solver.restarts_done());
            let cp = checkpoint.clone();
            let res = pool.install(|| {
                Executor::new(problem.clone(), solver)
                    .configure(|_| state)
                    .checkpointing(cp)
                    .ctrlc(handle_ctrlc)
                    .add_observer(observer, ObserverMode::Always)
                    .run()
            });
            let res = match res {
                Ok(res) => res,
                Err(_) if crate::interrupt::requested() => {
                    // stopped inside a generation: the last one's checkpoint stands
                    let (solver, state): (CmaEs, CmaesState) =
                        saved_at_interrupt(&checkpoint, &inv.out)?;
                    return finish_run(
                        &problem,
                        &manifest,
                        inv,
                        Ended {
                            best_x: state.get_best_param().cloned(),
                            best_cost: state.get_best_cost(),
                            evaluations: solver.evaluations(),
                            generations: solver.generation(),
                            wall_s: solver.elapsed_s(),
                            reason: crate::interrupt::MESSAGE.into(),
                            interrupted: true,
                        },
                        threads,
                        load0,
                    );
                }
                Err(e) => return Err(run_err(e)),
            };
            let interrupted = resave_if_interrupted(&checkpoint, &res.solver, &res.state)?;
            let reason = match res.solver.stop_reason() {
                Some(s) if !interrupted => s.describe().to_string(),
                _ => res
                    .state
                    .get_termination_reason()
                    .map_or("unknown".into(), |r| r.text().to_string()),
            };
            let (bx, bc) = (
                res.state.get_best_param().cloned(),
                res.state.get_best_cost(),
            );
            (
                bx,
                bc,
                res.solver.evaluations(),
                res.solver.generation(),
                res.solver.elapsed_s(),
                reason,
                interrupted,
            )
        }
        SolverKind::Pso => {
            let particles = spec
                .popsize
                .unwrap_or(crate::cmaes::default_popsize(problem.dim()));
            let (solver, state): (Pso, PsoState) = if inv.resume {
                checkpoint.load_for_resume()?
            } else {
                let bounds = BoxTransform::unit(problem.dim());
                let (solver, swarm) = pool.install(|| {
                    seeded_swarm(&problem, &bounds, &x0, spec.sigma0, particles, spec.seed)
                })?;
                let max_iters = match spec.budget {
                    Budget::Evaluations(n) => {
                        (n.saturating_sub(particles as u64)) / particles as u64
                    }
                    Budget::Seconds(_) => u64::MAX,
                };
                (
                    solver,
                    PsoState::new().population(swarm).max_iters(max_iters),
                )
            };
            let mut observer = observer;
            observer.evals_base = particles as u64;
            observer.popsize = particles as u64;
            let cp = checkpoint.clone();
            let timeout = match spec.budget {
                Budget::Seconds(s) => Some(std::time::Duration::from_secs_f64(s)),
                Budget::Evaluations(_) => None,
            };
            let res = pool.install(|| {
                let exec = Executor::new(problem.clone(), solver)
                    .configure(|_| state)
                    .checkpointing(cp)
                    .ctrlc(handle_ctrlc)
                    .add_observer(observer, ObserverMode::Always);
                match timeout {
                    Some(t) => exec.timeout(t).run(),
                    None => exec.run(),
                }
            });
            let res = match res {
                Ok(res) => res,
                Err(_) if crate::interrupt::requested() => {
                    let (_, state): (Pso, PsoState) = saved_at_interrupt(&checkpoint, &inv.out)?;
                    let iters = state.get_iter();
                    return finish_run(
                        &problem,
                        &manifest,
                        inv,
                        Ended {
                            best_x: state.get_best_param().map(|p| p.position.clone()),
                            best_cost: state.get_best_cost(),
                            evaluations: particles as u64 * (1 + iters),
                            generations: iters,
                            wall_s: start.elapsed().as_secs_f64(),
                            reason: crate::interrupt::MESSAGE.into(),
                            interrupted: true,
                        },
                        threads,
                        load0,
                    );
                }
                Err(e) => return Err(run_err(e)),
            };
            let interrupted = resave_if_interrupted(&checkpoint, &res.solver, &res.state)?;
            let reason = res
                .state
                .get_termination_reason()
                .map_or("unknown".into(), |r| r.text().to_string());
            let iters = res.state.get_iter();
            (
                res.state.get_best_param().map(|p| p.position.clone()),
                res.state.get_best_cost(),
                particles as u64 * (1 + iters),
                iters,
                start.elapsed().as_secs_f64(),
                reason,
                interrupted,
            )
        }
    };
    finish_run(
        &problem,
        &manifest,
        inv,
        Ended {
            best_x,
            best_cost,
            evaluations,
            generations,
            wall_s,
            reason,
            interrupted,
        },
        threads,
        load0,
    )
}

/// Whether argmin's executor stopped the search on Ctrl-C; if so the checkpoint is saved
/// again as not terminated: the executor reloads this file on resume and would stop at
/// once on a terminated state.
pub(crate) fn resave_if_interrupted<S, I>(
    cp: &RunCheckpoint,
    solver: &S,
    state: &I,
) -> Result<bool, OptimiseError>
where
    S: Serialize + serde::de::DeserializeOwned,
    I: State + Clone + ClearTermination + Serialize + serde::de::DeserializeOwned,
{
    let interrupted = matches!(
        state.get_termination_reason(),
        Some(TerminationReason::Interrupt)
    );
    if interrupted {
        let mut st = state.clone();
        st.clear_termination();
        Checkpoint::save(cp, solver, &st).map_err(|e| OptimiseError::Run(format!("{e:#}")))?;
    }
    Ok(interrupted)
}

/// How a search ended, before its result files are written.
struct Ended {
    best_x: Option<Vec<f64>>,
    best_cost: f64,
    evaluations: u64,
    generations: u64,
    wall_s: f64,
    reason: String,
    interrupted: bool,
}

/// The solver and state of the last generation's checkpoint, after an interrupt inside a
/// generation.
pub(crate) fn saved_at_interrupt<S, I>(
    cp: &RunCheckpoint,
    out: &Path,
) -> Result<(S, I), OptimiseError>
where
    S: Serialize + serde::de::DeserializeOwned,
    I: Serialize + serde::de::DeserializeOwned + ClearTermination,
{
    if !cp.exists() {
        return Err(OptimiseError::Interrupted(format!(
            "before the first generation finished: nothing was saved to resume; delete {} \
             and start again",
            out.display()
        )));
    }
    cp.load_for_resume()
}

/// Writes best.json and summary.json of a finished or interrupted search.
fn finish_run(
    problem: &WalkProblem,
    manifest: &Manifest,
    inv: &Invocation,
    end: Ended,
    threads: usize,
    load0: Option<f64>,
) -> Result<RunSummary, OptimiseError> {
    let spec = &manifest.spec;
    let Ended {
        best_x,
        best_cost,
        evaluations,
        generations,
        wall_s,
        reason,
        interrupted,
    } = end;
    let best_x = best_x.ok_or_else(|| OptimiseError::Run("no best point".into()))?;
    let report = finish(problem, &best_x)?;
    let params = problem.decode(&best_x)?;
    let mut params = params;
    params.notes = Some(format!(
        "metab walk optimise, run {}: {}; best cost {:.6}",
        manifest.run_id, spec.command, best_cost
    ));
    params.muscles = metab_gait::muscle_sets::MuscleSetName::of_file(spec.model.muscles.as_deref())
        .map(|n| n.as_str().to_string());
    params.model = spec
        .model
        .mjcf
        .as_deref()
        .and_then(metab_gait::body_models::repository_model_name)
        .filter(|name| name != "gait2d.xml");
    write_json(&inv.out.join("best.json"), &params)?;
    let summary = RunSummary {
        run_id: manifest.run_id.clone(),
        command: spec.command.clone(),
        solver: spec.solver,
        seed: spec.seed,
        budget: spec.budget,
        stop: reason,
        interrupted,
        evaluations,
        generations,
        wall_s,
        threads,
        load_average: [load0, load_average()],
        best_cost,
        meets_targets: meets_targets(&report.0, spec.settings.target_speed_m_per_s),
        best: report.0,
        winter_correlation_hip_knee_ankle: report.1,
    };
    write_json(&inv.out.join("summary.json"), &summary)?;
    Ok(summary)
}

/// The observer's error when the caller's stop flag is set.
const STOPPED: &str = "stopped by the caller";

/// Truncates a JSON-lines file to its last whole line (one ending in `\n`); returns the
/// number of bytes removed (0 when the file ends with a whole line, is empty or absent).
///
/// # Errors
/// [`OptimiseError::Io`] if the file exists but cannot be read or truncated.
pub fn repair_progress_log(path: &Path) -> Result<u64, OptimiseError> {
    let io = |source| OptimiseError::Io {
        path: path.display().to_string(),
        source,
    };
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(io(e)),
    };
    let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if keep == bytes.len() {
        return Ok(0);
    }
    let file = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(io)?;
    file.set_len(keep as u64).map_err(io)?;
    Ok((bytes.len() - keep) as u64)
}

/// Evaluate the best point again and correlate its angles with Winter's.
fn finish(
    problem: &WalkProblem,
    best: &[f64],
) -> Result<(Evaluation, Option<[f64; 3]>), OptimiseError> {
    let e = problem.evaluate(best);
    let p = problem.decode(best)?;
    let corr = problem
        .simulate(&p, true)
        .ok()
        .and_then(|o| winter_correlation(&o, p.step_duration_s).ok());
    Ok((e, corr))
}

/// The targets: speed within ±0.05 m/s, whole-body rate 4.0–4.6 W/kg, a clean step
/// (only the feet on the ground), and a small periodicity error: scaled mean square
/// `P ≤ 1` (RMS within one scale unit: 2.9° per leg angle, 1.1° trunk, 1 cm hip height,
/// 0.05 m/s hip velocity, 29°/s per leg angular velocity).
pub fn meets_targets(e: &Evaluation, speed: f64) -> bool {
    match (&e.summary, e.tier) {
        (Some(s), crate::problem::Tier::Clean) => {
            (s.mean_speed_m_per_s - speed).abs() <= 0.05
                && (4.0..=4.6).contains(&s.metabolic_rate_w_per_kg)
                && s.periodicity.scaled_ms <= 1.0
        }
        _ => false,
    }
}

fn new_run_id(spec: &RunSpec) -> String {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let solver = match spec.solver {
        SolverKind::Cmaes => "cmaes",
        SolverKind::Pso => "pso",
    };
    format!("{solver}-s{}-{secs}-{}", spec.seed, std::process::id())
}

/// SHA-256 of a run's definition (its JSON), sealed into its checkpoint.
fn settings_sha256(spec: &RunSpec) -> Result<String, OptimiseError> {
    let json = serde_json::to_string(spec)
        .map_err(|e| OptimiseError::Run(format!("serialising the run's settings: {e}")))?;
    Ok(crate::checkpoint::sha256_hex(json.as_bytes()))
}

/// 1-minute load average from /proc/loadavg (Linux), if readable.
pub fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Reads a JSON file of a run folder.
pub(crate) fn read_json<T: serde::de::DeserializeOwned>(p: &Path) -> Result<T, OptimiseError> {
    let text = std::fs::read_to_string(p).map_err(|source| OptimiseError::Io {
        path: p.display().to_string(),
        source,
    })?;
    serde_json::from_str(&text)
        .map_err(|e| OptimiseError::Checkpoint(format!("{}: {e}", p.display())))
}

pub(crate) fn write_json<T: Serialize>(p: &Path, v: &T) -> Result<(), OptimiseError> {
    let text = serde_json::to_string_pretty(v)
        .map_err(|e| OptimiseError::Run(format!("serialising {}: {e}", p.display())))?;
    std::fs::write(p, text + "\n").map_err(|source| OptimiseError::Io {
        path: p.display().to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repair_progress_log_keeps_whole_lines_only() {
        let dir = std::env::temp_dir().join(format!("metab-repair-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("progress.jsonl");
        assert_eq!(repair_progress_log(&p).unwrap(), 0); // absent
        std::fs::write(&p, "{\"a\":1}\n{\"a\":2}\n{\"a\"").unwrap();
        assert_eq!(repair_progress_log(&p).unwrap(), 4);
        assert_eq!(
            std::fs::read_to_string(&p).unwrap(),
            "{\"a\":1}\n{\"a\":2}\n"
        );
        assert_eq!(repair_progress_log(&p).unwrap(), 0);
        std::fs::write(&p, "{\"a").unwrap();
        assert_eq!(repair_progress_log(&p).unwrap(), 3);
        assert_eq!(std::fs::read(&p).unwrap(), b"");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn run_json_without_model_files_parses_as_the_shipped_model() {
        let mut spec = RunSpec::new(1.2, SolverKind::Cmaes, Budget::Evaluations(10), 1);
        let mut v = serde_json::to_value(&spec).unwrap();
        // a run.json written before the field existed
        assert!(v.as_object_mut().unwrap().remove("model").is_some());
        let old: RunSpec = serde_json::from_value(v).unwrap();
        assert_eq!(old.model, ModelFiles::default());
        assert_eq!(old, spec);
        // the files round-trip
        spec.model = ModelFiles {
            mjcf: Some("/m/gait2d-mjcontact.xml".into()),
            muscles: None,
            mjcf_sha256: Some("ab".repeat(32)),
            muscles_sha256: Some("cd".repeat(32)),
        };
        let back: RunSpec = serde_json::from_str(&serde_json::to_string(&spec).unwrap()).unwrap();
        assert_eq!(back, spec);
    }
}
