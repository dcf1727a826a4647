//! CMA-ES as an argmin [`Solver`].
//!
//! Hansen's standard (μ/μ_w, λ)-CMA-ES ("The CMA Evolution Strategy: A Tutorial",
//! arXiv:1604.00772, Fig. 6 / Table 1): logarithmic positive weights on the best
//! μ = ⌊λ/2⌋ samples, cumulative step-size adaptation (CSA), a rank-one update
//! through the evolution path `p_c` (with the `h_σ` stall) and a rank-μ update.
//! The eigendecomposition of `C` is refreshed lazily, whenever more than
//! `λ / ((c₁ + c_μ)·n·10)` evaluations have passed since the last one, as the
//! tutorial's reference code does. Optionally the run restarts IPOP-style (Auger &
//! Hansen 2005) with twice the population when it stops on its own criteria before its
//! budget ([`CmaesConfig::restarts`]).
//!
//! Determinism: every random number is drawn in the solver thread from a seeded
//! xoshiro256++ generator; the population is evaluated through argmin's
//! `bulk_cost` (rayon, results in population order), so the same seed gives a
//! bit-identical run at any number of threads.
//!
//! State: argmin's [`PopulationState`] — its `population` is the current
//! generation (in the problem's own coordinates, i.e. inside the box),
//! `individual`/`cost` the generation's best, and `best_individual`/`best_cost`
//! the best ever, which argmin's `update()` tracks. The distribution (mean, σ,
//! C, paths, RNG) lives in the solver, which is `serde`-serialisable so argmin's
//! checkpointing can save and restore a run exactly.

use std::collections::VecDeque;
use std::time::Instant;

use argmin::core::{
    CostFunction, Error, PopulationState, Problem, Solver, State, SyncAlias, TerminationReason,
    TerminationStatus, KV,
};
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand_xoshiro::rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::bounds::BoxTransform;
use crate::error::OptimiseError;

/// The argmin state type used by [`CmaEs`].
pub type CmaesState = PopulationState<Vec<f64>, f64>;

/// Settings of a CMA-ES run. All fields have defaults ([`CmaesConfig::default`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CmaesConfig {
    /// Initial step size σ₀ in internal units (with a box: in the box's units; for the unit
    /// box a fraction of its width). Default 0.3. Ignored when `initial_std` is given.
    pub sigma0: f64,
    /// Optional per-coordinate initial standard deviations. When given, σ₀ is their RMS and
    /// `C₀ = diag(std²)/σ₀²` (SCONE's per-parameter std convention). Default none.
    pub initial_std: Option<Vec<f64>>,
    /// Population size λ. Default `4 + ⌊3 ln n⌋`, rounded up to an even number.
    pub popsize: Option<usize>,
    /// Seed of the xoshiro256++ generator. Default 1.
    pub seed: u64,
    /// Optional box: candidates are mapped through its smooth periodic-reflective transform
    /// (never clipped). Default none (unbounded).
    pub bounds: Option<BoxTransform>,
    /// Stop after this many cost evaluations (counted across resumes). Default none.
    pub max_evals: Option<u64>,
    /// Stop after this much wall-clock time in seconds, accumulated across resumes. Default none.
    pub wall_budget_s: Option<f64>,
    /// Stop when the best costs of the last `10 + ⌈30n/λ⌉` generations and all of the current
    /// one lie within this range. Default 1e-11 (pycma).
    pub tol_fun: f64,
    /// Stop when σ·max(√Cᵢᵢ) and σ·max|p_c| both fall below this. Default 1e-11 (pycma).
    pub tol_x: f64,
    /// Stagnation window in generations: stop when, over the last window, neither the median
    /// of the best nor of the median costs in its last fifth improved on its first fifth.
    /// Default `⌊100 + 100·n^1.5/λ⌋` (pycma).
    pub tol_stagnation: Option<u64>,
    /// Stop when the condition number of C exceeds this. Default 1e14 (pycma).
    pub max_condition: f64,
    /// Run the first this many generations as separable CMA-ES (diagonal C, learning rates
    /// ×(n + 1.5)/3; Ros & Hansen 2008, pycma's `CMA_diagonal`), then continue with the
    /// full covariance. In large dimensions the diagonal learns the coordinate scales about
    /// n/3 times faster. Default 0 (full CMA-ES throughout).
    pub diagonal_generations: u64,
    /// IPOP restarts (Auger & Hansen 2005): when a run stops on one of its own criteria
    /// (tolfun, tolx, stagnation, condition) before the budget is used, start again from
    /// `x0` and σ₀ with twice the population, at most this many times. The best point is
    /// kept across restarts (argmin's state). Default 0.
    #[serde(default)]
    pub restarts: u32,
}

impl Default for CmaesConfig {
    fn default() -> Self {
        CmaesConfig {
            sigma0: 0.3,
            initial_std: None,
            popsize: None,
            seed: 1,
            bounds: None,
            max_evals: None,
            wall_budget_s: None,
            tol_fun: 1e-11,
            tol_x: 1e-11,
            tol_stagnation: None,
            max_condition: 1e14,
            diagonal_generations: 0,
            restarts: 0,
        }
    }
}

/// Default population size `4 + ⌊3 ln n⌋`, rounded up to an even number (fits 2 threads).
pub fn default_popsize(n: usize) -> usize {
    let l = 4 + (3.0 * (n.max(1) as f64).ln()).floor() as usize;
    l + l % 2
}

/// Why a CMA-ES run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum CmaesStop {
    /// `max_evals` reached.
    MaxEvals,
    /// `wall_budget_s` used up.
    WallBudget,
    /// `tol_fun`: costs flat.
    TolFun,
    /// `tol_x`: steps tiny.
    TolX,
    /// No median improvement over the stagnation window.
    Stagnation,
    /// Condition number of C above `max_condition`.
    Condition,
}

impl CmaesStop {
    /// Short human-readable description.
    pub fn describe(self) -> &'static str {
        match self {
            CmaesStop::MaxEvals => "evaluation budget used",
            CmaesStop::WallBudget => "wall-clock budget used",
            CmaesStop::TolFun => "tolfun: costs flat",
            CmaesStop::TolX => "tolx: steps tiny",
            CmaesStop::Stagnation => "stagnation: no median improvement",
            CmaesStop::Condition => "condition number of C too large",
        }
    }

    fn reason(self) -> TerminationReason {
        match self {
            CmaesStop::WallBudget => TerminationReason::Timeout,
            CmaesStop::TolFun | CmaesStop::TolX => TerminationReason::SolverConverged,
            other => TerminationReason::SolverExit(other.describe().to_string()),
        }
    }
}

/// Strategy constants (Hansen's tutorial, Table 1), fixed by n and λ.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Strategy {
    n: usize,
    lambda: usize,
    mu: usize,
    weights: Vec<f64>,
    mueff: f64,
    cc: f64,
    cs: f64,
    c1: f64,
    cmu: f64,
    damps: f64,
    chi_n: f64,
    c1_sep: f64,
    cmu_sep: f64,
}

impl Strategy {
    /// Default strategy parameters of the (μ/μ_w, λ)-CMA-ES (Hansen 2016, Table 1).
    fn new(n: usize, lambda: usize) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let cs = (mueff + 2.0) / (nf + mueff + 5.0);
        let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
        let cmu = (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
        let damps = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        // Separable CMA-ES rates (Ros & Hansen 2008).
        let c1_sep = (c1 * (nf + 1.5) / 3.0).min(0.5);
        let cmu_sep = (1.0 - c1_sep).min(cmu * (nf + 1.5) / 3.0);
        Strategy {
            c1_sep,
            cmu_sep,
            n,
            lambda,
            mu,
            weights,
            mueff,
            cc,
            cs,
            c1,
            cmu,
            damps,
            chi_n,
        }
    }
}

/// CMA-ES solver for argmin (see the module docs).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CmaEs {
    cfg: CmaesConfig,
    strat: Strategy,
    x0: Vec<f64>,
    /// Mean in internal coordinates.
    mean: DVector<f64>,
    sigma: f64,
    pc: DVector<f64>,
    ps: DVector<f64>,
    c: DMatrix<f64>,
    /// Eigenvectors of C (columns).
    b: DMatrix<f64>,
    /// Square roots of the eigenvalues of C.
    d: DVector<f64>,
    evals_at_eigen: u64,
    generation: u64,
    evals: u64,
    rng: Xoshiro256PlusPlus,
    /// (best, median) cost of each recent generation, oldest first.
    history: VecDeque<(f64, f64)>,
    /// Costs of the latest generation, sorted ascending.
    last_sorted: Vec<f64>,
    elapsed_s: f64,
    #[serde(skip)]
    last_tick: Option<Instant>,
    stop: Option<CmaesStop>,
    /// Restarts done (IPOP, [`CmaesConfig::restarts`]).
    #[serde(default)]
    restarts_done: u32,
    /// Generation at which the current restart began (the separable phase and the
    /// stagnation test count from it).
    #[serde(default)]
    restart_generation: u64,
}

impl CmaEs {
    /// A solver starting at `x0` (in the problem's coordinates; inside `cfg.bounds` if given).
    pub fn new(x0: Vec<f64>, cfg: CmaesConfig) -> Result<Self, OptimiseError> {
        let n = x0.len();
        if n == 0 {
            return Err(OptimiseError::InvalidConfig(
                "the starting point is empty".into(),
            ));
        }
        if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
            return Err(OptimiseError::InvalidConfig(format!(
                "starting point coordinate {i} is not finite"
            )));
        }
        if let Some(b) = cfg.bounds.as_ref().filter(|b| b.dim() != n) {
            return Err(OptimiseError::DimensionMismatch {
                what: "bounds",
                expected: n,
                got: b.dim(),
            });
        }
        let start = Start::of(&cfg, &x0)?;
        let lambda = cfg.popsize.unwrap_or_else(|| default_popsize(n));
        if lambda < 4 {
            return Err(OptimiseError::InvalidConfig(format!(
                "population size must be at least 4, got {lambda}"
            )));
        }
        if let Some(w) = cfg.wall_budget_s {
            if w.is_nan() || w <= 0.0 {
                return Err(OptimiseError::InvalidConfig(format!(
                    "wall budget must be positive, got {w} s"
                )));
            }
        }
        Ok(CmaEs {
            strat: Strategy::new(n, lambda),
            x0,
            mean: start.mean,
            sigma: start.sigma,
            pc: DVector::zeros(n),
            ps: DVector::zeros(n),
            c: start.c,
            b: DMatrix::identity(n, n),
            d: start.d,
            evals_at_eigen: 0,
            generation: 0,
            evals: 0,
            rng: Xoshiro256PlusPlus::seed_from_u64(cfg.seed),
            history: VecDeque::new(),
            last_sorted: Vec::new(),
            elapsed_s: 0.0,
            last_tick: None,
            stop: None,
            restarts_done: 0,
            restart_generation: 0,
            cfg,
        })
    }

    /// IPOP restart: the initial distribution again (mean `x0`, σ₀, C₀) with twice the
    /// population; the generation and evaluation counts and the random stream go on.
    fn restart(&mut self) -> Result<(), OptimiseError> {
        let n = self.strat.n;
        let start = Start::of(&self.cfg, &self.x0)?;
        self.strat = Strategy::new(n, 2 * self.strat.lambda);
        self.mean = start.mean;
        self.sigma = start.sigma;
        self.pc = DVector::zeros(n);
        self.ps = DVector::zeros(n);
        self.c = start.c;
        self.b = DMatrix::identity(n, n);
        self.d = start.d;
        self.evals_at_eigen = self.evals;
        self.history.clear();
        self.restarts_done += 1;
        self.restart_generation = self.generation;
        Ok(())
    }

    /// Restarts done so far (IPOP).
    pub fn restarts_done(&self) -> u32 {
        self.restarts_done
    }

    /// Problem dimension n.
    pub fn dim(&self) -> usize {
        self.strat.n
    }

    /// Population size λ.
    pub fn popsize(&self) -> usize {
        self.strat.lambda
    }

    /// Number of parents μ.
    pub fn mu(&self) -> usize {
        self.strat.mu
    }

    /// Current step size σ.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Generations completed.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Cost evaluations so far (including the starting point), across resumes.
    pub fn evaluations(&self) -> u64 {
        self.evals
    }

    /// Wall-clock seconds spent in this run, accumulated across resumes.
    pub fn elapsed_s(&self) -> f64 {
        self.elapsed_s
    }

    /// Why the run stopped, if it stopped through one of CMA-ES's own criteria.
    pub fn stop_reason(&self) -> Option<CmaesStop> {
        self.stop
    }

    /// The configuration.
    pub fn config(&self) -> &CmaesConfig {
        &self.cfg
    }

    /// Distribution mean in the problem's coordinates (inside the box, if any).
    pub fn mean(&self) -> Vec<f64> {
        self.to_problem(self.mean.as_slice())
    }

    /// Ratio of the longest to the shortest axis of C (√condition).
    pub fn axis_ratio(&self) -> f64 {
        self.d.max() / self.d.min()
    }

    /// Sorted costs of the latest generation (ascending; NaN ranked as +∞).
    pub fn last_generation_costs(&self) -> &[f64] {
        &self.last_sorted
    }

    fn to_problem(&self, u: &[f64]) -> Vec<f64> {
        match &self.cfg.bounds {
            Some(b) => b.to_box(u),
            None => u.to_vec(),
        }
    }

    /// Refresh B and D from C (symmetric eigendecomposition, lower triangle).
    fn update_eigen(&mut self) -> Result<(), OptimiseError> {
        if self.c.iter().any(|v| !v.is_finite()) {
            return Err(OptimiseError::NumericalBreakdown {
                generation: self.generation,
            });
        }
        // Enforce exact symmetry before decomposing.
        let n = self.strat.n;
        for i in 0..n {
            for j in 0..i {
                let v = 0.5 * (self.c[(i, j)] + self.c[(j, i)]);
                self.c[(i, j)] = v;
                self.c[(j, i)] = v;
            }
        }
        let eig = SymmetricEigen::new(self.c.clone());
        let max_ev = eig.eigenvalues.max();
        if !(max_ev.is_finite() && max_ev > 0.0) {
            return Err(OptimiseError::NumericalBreakdown {
                generation: self.generation,
            });
        }
        // Rounding can leave tiny negative eigenvalues; floor them (the condition test stops
        // the run long before this matters).
        let floor = max_ev * 1e-20;
        self.d = eig.eigenvalues.map(|v| v.max(floor).sqrt());
        self.b = eig.eigenvectors;
        self.evals_at_eigen = self.evals;
        Ok(())
    }

    fn eigen_due(&self) -> bool {
        let s = &self.strat;
        let gap = s.lambda as f64 / ((s.c1 + s.cmu) * s.n as f64 * 10.0);
        (self.evals - self.evals_at_eigen) as f64 > gap
    }

    /// One standard normal pair (Box–Muller on two 53-bit uniforms).
    fn normal_pair(&mut self) -> (f64, f64) {
        let u1 = 1.0 - unit_f64(self.rng.next_u64()); // (0, 1]
        let u2 = unit_f64(self.rng.next_u64());
        let r = (-2.0 * u1.ln()).sqrt();
        let t = std::f64::consts::TAU * u2;
        (r * t.cos(), r * t.sin())
    }

    /// λ standard normal vectors as the columns of an n×λ matrix.
    fn sample_z(&mut self) -> DMatrix<f64> {
        let (n, l) = (self.strat.n, self.strat.lambda);
        let total = n * l;
        let mut buf = Vec::with_capacity(total + 1);
        while buf.len() < total {
            let (a, b) = self.normal_pair();
            buf.push(a);
            buf.push(b);
        }
        buf.truncate(total);
        DMatrix::from_vec(n, l, buf)
    }

    fn tick(&mut self) {
        let now = Instant::now();
        if let Some(t) = self.last_tick {
            self.elapsed_s += now.duration_since(t).as_secs_f64();
        }
        self.last_tick = Some(now);
    }

    fn stagnation_window(&self) -> usize {
        let s = &self.strat;
        self.cfg
            .tol_stagnation
            .map(|g| g as usize)
            .unwrap_or_else(|| {
                (100.0 + 100.0 * (s.n as f64).powf(1.5) / s.lambda as f64).floor() as usize
            })
    }

    fn tolfun_window(&self) -> usize {
        let s = &self.strat;
        10 + (30.0 * s.n as f64 / s.lambda as f64).ceil() as usize
    }

    /// Check CMA-ES's own stopping criteria (in a fixed order).
    fn check_stop(&self) -> Option<CmaesStop> {
        if let Some(m) = self.cfg.max_evals {
            if self.evals >= m {
                return Some(CmaesStop::MaxEvals);
            }
        }
        if let Some(w) = self.cfg.wall_budget_s {
            let running = self.last_tick.map_or(0.0, |t| t.elapsed().as_secs_f64());
            if self.elapsed_s + running >= w {
                return Some(CmaesStop::WallBudget);
            }
        }
        if self.generation == 0 {
            return None;
        }
        let tw = self.tolfun_window();
        if self.history.len() >= tw {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for &(b, _) in self.history.iter().rev().take(tw) {
                lo = lo.min(b);
                hi = hi.max(b);
            }
            for &f in &self.last_sorted {
                lo = lo.min(f);
                hi = hi.max(f);
            }
            if hi - lo < self.cfg.tol_fun {
                return Some(CmaesStop::TolFun);
            }
        }
        let sd_max = (0..self.strat.n)
            .map(|i| self.c[(i, i)].sqrt())
            .fold(0.0f64, f64::max);
        let pc_max = self.pc.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if self.sigma * sd_max < self.cfg.tol_x && self.sigma * pc_max < self.cfg.tol_x {
            return Some(CmaesStop::TolX);
        }
        let sw = self.stagnation_window();
        if sw >= 5 && self.history.len() >= sw {
            let win: Vec<(f64, f64)> = self.history.iter().rev().take(sw).rev().copied().collect();
            let fifth = sw / 5;
            let first = &win[..fifth];
            let last = &win[sw - fifth..];
            let med = |v: Vec<f64>| median(&v);
            let best_first = med(first.iter().map(|p| p.0).collect());
            let best_last = med(last.iter().map(|p| p.0).collect());
            let med_first = med(first.iter().map(|p| p.1).collect());
            let med_last = med(last.iter().map(|p| p.1).collect());
            if best_last >= best_first && med_last >= med_first {
                return Some(CmaesStop::Stagnation);
            }
        }
        let ar = self.axis_ratio();
        if ar * ar > self.cfg.max_condition {
            return Some(CmaesStop::Condition);
        }
        None
    }
}

/// The search distribution a run (and each IPOP restart) starts from.
struct Start {
    /// `x0` in the solver's coordinates (through the bounds' transform, if any).
    mean: DVector<f64>,
    /// σ₀.
    sigma: f64,
    /// C₀ = diag(d0²).
    c: DMatrix<f64>,
    /// The axis lengths d0 of C₀.
    d: DVector<f64>,
}

impl Start {
    /// The start of `cfg` at `x0` (bounds of `x0`'s dimension, checked by the caller).
    fn of(cfg: &CmaesConfig, x0: &[f64]) -> Result<Start, OptimiseError> {
        let u0 = match &cfg.bounds {
            Some(b) => b.from_box(x0)?,
            None => x0.to_vec(),
        };
        let (sigma, d) = initial_distribution(cfg, x0.len())?;
        Ok(Start {
            mean: DVector::from_vec(u0),
            sigma,
            c: DMatrix::from_diagonal(&d.map(|v| v * v)),
            d,
        })
    }
}

/// σ₀ and the axis lengths of C₀ = diag(d0²) of a configuration (see
/// [`CmaesConfig::sigma0`] and [`CmaesConfig::initial_std`]).
fn initial_distribution(cfg: &CmaesConfig, n: usize) -> Result<(f64, DVector<f64>), OptimiseError> {
    Ok(match &cfg.initial_std {
        Some(s) => {
            if s.len() != n {
                return Err(OptimiseError::DimensionMismatch {
                    what: "initial_std",
                    expected: n,
                    got: s.len(),
                });
            }
            if s.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(OptimiseError::InvalidConfig(
                    "initial_std must be positive and finite".into(),
                ));
            }
            let rms = (s.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
            (rms, DVector::from_iterator(n, s.iter().map(|v| v / rms)))
        }
        None => {
            if !(cfg.sigma0.is_finite() && cfg.sigma0 > 0.0) {
                return Err(OptimiseError::InvalidConfig(format!(
                    "sigma0 must be positive and finite, got {}",
                    cfg.sigma0
                )));
            }
            (cfg.sigma0, DVector::from_element(n, 1.0))
        }
    })
}

/// A 53-bit uniform in [0, 1) from 64 random bits.
fn unit_f64(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Median of a slice (NaN-free input assumed; NaN costs are mapped to +∞ before).
fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let k = s.len();
    if k == 0 {
        f64::NAN
    } else if k % 2 == 1 {
        s[k / 2]
    } else {
        0.5 * (s[k / 2 - 1] + s[k / 2])
    }
}

impl<O> Solver<O, CmaesState> for CmaEs
where
    O: CostFunction<Param = Vec<f64>, Output = f64> + SyncAlias,
{
    fn name(&self) -> &str {
        "CMA-ES"
    }

    /// Evaluates the starting point (one evaluation) so the best-so-far is meaningful from
    /// the start, and starts the wall clock.
    fn init(
        &mut self,
        problem: &mut Problem<O>,
        state: CmaesState,
    ) -> Result<(CmaesState, Option<KV>), Error> {
        self.tick();
        let x0 = self.x0.clone();
        let f0 = sanitize(problem.cost(&x0)?);
        self.evals += 1;
        Ok((state.individual(x0).cost(f0), None))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        state: CmaesState,
    ) -> Result<(CmaesState, Option<KV>), Error> {
        if self.last_tick.is_none() {
            self.tick(); // resumed from a checkpoint: the clock restarts here
        }
        // (generations of the current restart)
        let run_generation = self.generation - self.restart_generation;
        let diagonal = run_generation < self.cfg.diagonal_generations;
        if !diagonal && self.eigen_due() {
            self.update_eigen()?;
        }
        let (n, lambda, mu) = (self.strat.n, self.strat.lambda, self.strat.mu);

        // Sample: y_k = B D z_k, u_k = m + σ y_k (internal), x_k = T(u_k) (problem).
        let z = self.sample_z();
        let bd = &self.b * DMatrix::from_diagonal(&self.d);
        let y = &bd * &z;
        let xs: Vec<Vec<f64>> = (0..lambda)
            .map(|k| {
                let u: Vec<f64> = (0..n)
                    .map(|i| self.mean[i] + self.sigma * y[(i, k)])
                    .collect();
                self.to_problem(&u)
            })
            .collect();

        // Evaluate in parallel (rayon through argmin); results come back in population order.
        let costs: Vec<f64> = problem.bulk_cost(&xs)?.into_iter().map(sanitize).collect();
        self.evals += lambda as u64;

        // Rank (stable: ties keep population order).
        let mut order: Vec<usize> = (0..lambda).collect();
        order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));

        // Recombination: y_w = Σ wᵢ y_{i:λ}, z_w = Σ wᵢ z_{i:λ}.
        let s = &self.strat;
        let mut yw = DVector::<f64>::zeros(n);
        let mut zw = DVector::<f64>::zeros(n);
        for (i, &k) in order.iter().take(mu).enumerate() {
            yw.axpy(s.weights[i], &y.column(k), 1.0);
            zw.axpy(s.weights[i], &z.column(k), 1.0);
        }
        self.mean.axpy(self.sigma, &yw, 1.0);

        // CSA path: p_σ ← (1 − c_σ) p_σ + √(c_σ(2 − c_σ)μ_eff) C^{-1/2} y_w, C^{-1/2} y_w = B z_w.
        let bzw = &self.b * &zw;
        self.ps *= 1.0 - s.cs;
        self.ps
            .axpy((s.cs * (2.0 - s.cs) * s.mueff).sqrt(), &bzw, 1.0);
        let ps_norm = self.ps.norm();
        let gen1 = (run_generation + 1) as f64;
        let hsig = ps_norm / (1.0 - (1.0 - s.cs).powf(2.0 * gen1)).sqrt() / s.chi_n
            < 1.4 + 2.0 / (n as f64 + 1.0);
        let hsig_f = if hsig { 1.0 } else { 0.0 };

        // Rank-one path: p_c ← (1 − c_c) p_c + h_σ √(c_c(2 − c_c)μ_eff) y_w.
        self.pc *= 1.0 - s.cc;
        self.pc
            .axpy(hsig_f * (s.cc * (2.0 - s.cc) * s.mueff).sqrt(), &yw, 1.0);

        // Covariance: C ← (1 − c₁ − c_μ) C + c₁ (p_c p_cᵀ + δ(h_σ) C) + c_μ Σ wᵢ yᵢ yᵢᵀ.
        let delta_h = (1.0 - hsig_f) * s.cc * (2.0 - s.cc);
        let mut yw_mat = DMatrix::<f64>::zeros(n, mu);
        for (i, &k) in order.iter().take(mu).enumerate() {
            let sw = s.weights[i].sqrt();
            for r in 0..n {
                yw_mat[(r, i)] = sw * y[(r, k)];
            }
        }
        if diagonal {
            // Separable update: diagonal of the same formula with the faster rates; B = I.
            let (c1, cmu) = (s.c1_sep, s.cmu_sep);
            for r in 0..n {
                let rmu: f64 = (0..mu).map(|i| yw_mat[(r, i)] * yw_mat[(r, i)]).sum();
                self.c[(r, r)] = (1.0 - c1 - cmu + c1 * delta_h) * self.c[(r, r)]
                    + c1 * self.pc[r] * self.pc[r]
                    + cmu * rmu;
                self.d[r] = self.c[(r, r)].sqrt();
            }
            self.evals_at_eigen = self.evals;
        } else {
            let rank_mu = &yw_mat * yw_mat.transpose();
            let rank_one = &self.pc * self.pc.transpose();
            self.c *= 1.0 - s.c1 - s.cmu + s.c1 * delta_h;
            self.c += rank_one * s.c1 + rank_mu * s.cmu;
        }

        // Step size (CSA), with the exponent capped at 1 as in Hansen's reference code.
        let expo = ((s.cs / s.damps) * (ps_norm / s.chi_n - 1.0)).min(1.0);
        self.sigma *= expo.exp();
        if !self.sigma.is_finite() || self.sigma <= 0.0 {
            return Err(OptimiseError::NumericalBreakdown {
                generation: self.generation,
            }
            .into());
        }

        // Keep the mean within one period of the box transform (changes no candidate).
        if let Some(bx) = &self.cfg.bounds {
            for i in 0..n {
                self.mean[i] = bx.recentre(i, self.mean[i]);
            }
        }

        self.generation += 1;
        let sorted: Vec<f64> = order.iter().map(|&k| costs[k]).collect();
        let gen_best = sorted[0];
        let gen_median = median(&sorted);
        self.history.push_back((gen_best, gen_median));
        let keep = self.stagnation_window().max(self.tolfun_window());
        while self.history.len() > keep {
            self.history.pop_front();
        }
        self.last_sorted = sorted;
        self.tick();

        let best_x = xs[order[0]].clone();
        let kv = argmin::kv!(
            "sigma" => self.sigma;
            "evals" => self.evals;
            "elapsed_s" => self.elapsed_s();
            "gen_best" => gen_best;
            "gen_median" => gen_median;
            "axis_ratio" => self.axis_ratio();
            "popsize" => lambda as u64;
            "restarts" => u64::from(self.restarts_done);
        );
        Ok((
            state.individual(best_x).cost(gen_best).population(xs),
            Some(kv),
        ))
    }

    fn terminate(&mut self, _state: &CmaesState) -> TerminationStatus {
        match self.check_stop() {
            Some(
                CmaesStop::TolFun | CmaesStop::TolX | CmaesStop::Stagnation | CmaesStop::Condition,
            ) if self.restarts_done < self.cfg.restarts => match self.restart() {
                Ok(()) => TerminationStatus::NotTerminated,
                Err(e) => TerminationStatus::Terminated(TerminationReason::SolverExit(format!(
                    "restart failed: {e}"
                ))),
            },
            Some(stop) => {
                self.stop = Some(stop);
                TerminationStatus::Terminated(stop.reason())
            }
            None => TerminationStatus::NotTerminated,
        }
    }
}

/// NaN (a blown-up evaluation) ranks last, like +∞.
fn sanitize(f: f64) -> f64 {
    if f.is_nan() {
        f64::INFINITY
    } else {
        f
    }
}

/// Best point and cost of a finished CMA-ES state (in the problem's coordinates).
pub fn best_of(state: &CmaesState) -> Option<(Vec<f64>, f64)> {
    state
        .get_best_param()
        .map(|p| (p.clone(), state.get_best_cost()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_popsize_is_even_and_matches_hansen() {
        assert_eq!(default_popsize(10), 10); // 4 + ⌊6.9⌋
        assert_eq!(default_popsize(121), 18); // 4 + ⌊14.4⌋
        assert_eq!(default_popsize(2), 6); // 4 + ⌊2.08⌋ = 6
        assert_eq!(default_popsize(3), 8); // 4 + ⌊3.3⌋ = 7 → 8
        for n in 1..300 {
            assert_eq!(default_popsize(n) % 2, 0);
        }
    }

    #[test]
    fn strategy_constants_are_consistent() {
        let s = Strategy::new(121, 18);
        assert_eq!(s.mu, 9);
        assert!((s.weights.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        assert!(s.weights.windows(2).all(|w| w[0] > w[1]));
        assert!(s.mueff > 1.0 && s.mueff < 9.0);
        assert!(s.c1 + s.cmu < 1.0 && s.cs < 1.0 && s.cc < 1.0 && s.damps >= 1.0);
        assert!((s.chi_n - (121f64).sqrt()).abs() < 0.05);
    }

    #[test]
    fn normals_have_unit_moments() {
        let mut es = CmaEs::new(vec![0.0; 5], CmaesConfig::default()).unwrap();
        let m = 200_000;
        let (mut s1, mut s2) = (0.0, 0.0);
        for _ in 0..m / 2 {
            let (a, b) = es.normal_pair();
            s1 += a + b;
            s2 += a * a + b * b;
        }
        let mean = s1 / m as f64;
        let var = s2 / m as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.01, "var {var}");
    }

    #[test]
    fn bad_configs_are_typed_errors() {
        assert!(CmaEs::new(vec![], CmaesConfig::default()).is_err());
        assert!(CmaEs::new(vec![f64::NAN], CmaesConfig::default()).is_err());
        let cfg = CmaesConfig {
            sigma0: -1.0,
            ..Default::default()
        };
        assert!(CmaEs::new(vec![0.0], cfg).is_err());
        let cfg = CmaesConfig {
            bounds: Some(BoxTransform::unit(2)),
            ..Default::default()
        };
        assert!(CmaEs::new(vec![0.5, 1.5], cfg.clone()).is_err());
        assert!(CmaEs::new(vec![0.5], cfg).is_err());
        let cfg = CmaesConfig {
            popsize: Some(2),
            ..Default::default()
        };
        assert!(CmaEs::new(vec![0.0; 3], cfg).is_err());
    }
}
