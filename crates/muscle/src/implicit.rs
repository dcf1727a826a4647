//! Implicit (backward-Euler) update of one muscle over a time step, for simulations.
//!
//! Given the state at the start of the step, the musculotendon length LMTU⁺ at its end
//! and the excitation STIM (held constant over the step):
//! 1. ACT is advanced **exactly** for the constant STIM ([`activation_step_exact`]);
//! 2. LCE⁺ solves `F_SEE(LMTU⁺ − LCE⁺) = ACT⁺·FMAX·f((LCE⁺ − LCE)/(dt·LCEOPT), FISO(LCE⁺))`
//!    by a safeguarded Newton iteration: the root is bracketed from the start, a Newton
//!    step that leaves the bracket or does not shrink fast enough is replaced by
//!    bisection, and the iteration count is capped ([`ImplicitOptions::max_iter`]).
//!
//! The velocity reported, `VCE = (LCE⁺ − LCE)·(1/dt)`, is the one the update used, and the
//! force reported is `FCE = F_SEE(LMTU⁺ − LCE⁺)` (equal to the CE force to within the
//! solver tolerance), so the CE work of the step is exactly `−FCE·VCE·dt`
//! ([`StepOutput::ce_work`]) — the same discretisation as the state update.
//!
//! Inside the solver the concentric hyperbola is continued below `−vmax` (where it gives
//! negative force): this keeps the residual strictly increasing in VCE, so a slack tendon
//! gives the CE its unloaded shortening speed at the new length. The root always has
//! `FCE ≥ 0`, i.e. lies on the physical branches.
//!
//! In a simulation, [`step_implicit_memo`] starts each solve from the CE velocity of the
//! previous steps, extrapolated, and reuses the activation decay factor while the
//! excitation is constant; with a tolerance of 1e-6 (the gait model's) the warm-started
//! solve takes 1.4 residual evaluations on average at dt = 2 ms. (A single Newton step
//! per step — linearly
//! implicit Euler — was tried and rejected on the stiff case of numerics.md, glutei at
//! ACT_min released from 0.2·FMAX at dt = 2 ms: from the warm start the SEE force swung
//! 112 → 34 → 104 N around its 17 N equilibrium; from LCE it relaxed monotonically but
//! lagged the reference by 29 % of the initial excess force, against 2 % for this solve.)

use serde::{Deserialize, Serialize};

use crate::activation::{activation_step_exact, effective_stim};
use crate::error::{finite, MuscleError};
#[cfg(doc)]
use crate::force_velocity::ForceVelocity;
use crate::force_velocity::{afactor, afactor_lanes};
use crate::params::MuscleParams;
use crate::see::{see_force, see_force_slope};
use crate::state::{check_inputs, MuscleState};

/// Settings of the implicit CE-length solve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImplicitOptions {
    /// Most iterations (Newton or bisection) before giving up with
    /// [`MuscleError::NotConverged`]. Default 60 (bisection alone would need about 35 to
    /// shrink a 0.1 m bracket to the default tolerance; Newton usually takes 3–6).
    pub max_iter: u32,
    /// Convergence tolerance on the LCE⁺ update, as a fraction of LCEOPT. Default 1e-10:
    /// the iteration stops once a Newton correction is below it (and applies that last
    /// correction, so the error left is of order its square), or once the bracket is
    /// narrower than it. With a warm start, 1e-6 saves about one residual evaluation per
    /// step and changes the forces by less than 1e-3 of the timestep error at dt =
    /// 0.5–2 ms (tests/implicit.rs).
    pub tol_lce_rel: f64,
}

impl Default for ImplicitOptions {
    fn default() -> Self {
        ImplicitOptions {
            max_iter: 60,
            tol_lce_rel: 1e-10,
        }
    }
}

/// What one muscle carries from one implicit step to the next in a simulation
/// ([`step_implicit_memo`]): the CE velocities of the last four steps, extrapolated by
/// the cubic through them to start the next solve at
/// `LCE + (4·(VCE + VCE_prev2) − 6·VCE_prev − VCE_prev3)·dt` ([`StepMemo::lce_guess`]),
/// and the
/// activation decay factor `exp(−(c1·u + c2)·dt)` of the last
/// effective excitation and step, reused while they stay the same (the excitation is
/// piecewise constant), which gives the same bits as computing it anew.
///
/// One memo per muscle; `StepMemo::default()` starts from rest (VCE = 0).
///
/// The extrapolated guess is within the tolerance of the root after one residual
/// evaluation more often than lower orders where the motion is smooth (evaluations per
/// muscle-step on the gait bench at dt = 2 ms, tolerance 1e-6: 2.2 from `LCE + VCE·dt`,
/// 1.78 from the linear `LCE + (2·VCE − VCE_prev)·dt`, 1.49 from the quadratic through
/// three velocities, 1.38 from this one; the quartic gains only 0.01 more in an offline
/// replay); after a jump of the excitation it overshoots for a few steps, which the
/// safeguarded iteration absorbs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMemo {
    /// CE velocity of the last step, m/s.
    pub vce: f64,
    /// CE velocity of the step before that, m/s.
    pub vce_prev: f64,
    /// CE velocity of the step before `vce_prev`, m/s.
    pub vce_prev2: f64,
    /// CE velocity of the step before `vce_prev2`, m/s.
    pub vce_prev3: f64,
    /// Exponent `−(c1·u + c2)·dt` of the cached decay factor.
    exponent: f64,
    /// `exp(exponent)`.
    decay: f64,
}

impl Default for StepMemo {
    fn default() -> Self {
        StepMemo {
            vce: 0.0,
            vce_prev: 0.0,
            vce_prev2: 0.0,
            vce_prev3: 0.0,
            exponent: 0.0,
            decay: 1.0,
        }
    }
}

impl StepMemo {
    /// A memo for a muscle moving at CE velocity `vce` (m/s), nothing cached.
    pub fn with_vce(vce: f64) -> Self {
        StepMemo {
            vce,
            vce_prev: vce,
            vce_prev2: vce,
            vce_prev3: vce,
            ..StepMemo::default()
        }
    }

    /// The starting guess for LCE⁺ of a muscle at `lce` (m): the CE velocity extrapolated
    /// by the cubic through the last four steps',
    /// `LCE + (4·(VCE + VCE_prev2) − 6·VCE_prev − VCE_prev3)·dt`.
    #[inline(always)]
    pub fn lce_guess(&self, lce: f64, dt: f64) -> f64 {
        lce + (4.0 * (self.vce + self.vce_prev2) - 6.0 * self.vce_prev - self.vce_prev3) * dt
    }

    /// Records the CE velocity `vce` (m/s) of the step just taken.
    #[inline(always)]
    fn push(&mut self, vce: f64) {
        self.vce_prev3 = self.vce_prev2;
        self.vce_prev2 = self.vce_prev;
        self.vce_prev = self.vce;
        self.vce = vce;
    }

    /// `exp(x)`, from the cache if `x` is the exponent of the last call.
    #[inline]
    fn decay(&mut self, x: f64) -> f64 {
        if x != self.exponent {
            self.exponent = x;
            self.decay = x.exp();
        }
        self.decay
    }
}

/// The result of one implicit step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutput {
    /// State at the end of the step (ACT⁺, LCE⁺).
    pub state: MuscleState,
    /// CE velocity over the step, `(LCE⁺ − LCE)·(1/dt)`, m/s (negative while shortening).
    pub vce: f64,
    /// CE force = SEE force at the end of the step, N (≥ 0). This is the musculotendon
    /// force to apply to the skeleton.
    pub fce: f64,
    /// FISO at LCE⁺.
    pub fiso: f64,
    /// The excitation of the step.
    pub stim: f64,
    /// The step, s.
    pub dt: f64,
    /// Solver iterations used.
    pub iterations: u32,
}

impl Default for StepOutput {
    /// All zeros (a placeholder for [`step_implicit_batch`]'s output).
    fn default() -> Self {
        StepOutput {
            state: MuscleState { act: 0.0, lce: 0.0 },
            vce: 0.0,
            fce: 0.0,
            fiso: 0.0,
            stim: 0.0,
            dt: 0.0,
            iterations: 0,
        }
    }
}

impl StepOutput {
    /// Work done by the CE over the step, `−FCE·VCE·dt`, J (positive while shortening).
    #[inline]
    pub fn ce_work(&self) -> f64 {
        -self.fce * self.vce * self.dt
    }
}

/// State of the safeguarded Newton iteration for an increasing function on `[lo, hi]` with
/// `g(lo) < 0 < g(hi)` (or `g` zero at one end): Newton where it stays inside the bracket
/// and shrinks the step at least by half, bisection otherwise.
#[derive(Debug, Clone, Copy)]
struct Bracketed {
    x: f64,
    lo: f64,
    hi: f64,
    /// Last step and the one before (Numerical Recipes' rtsafe rule: take Newton only if
    /// it is less than half the step before last, else bisect).
    dx: f64,
    dx_old: f64,
    last_r: f64,
    tol: f64,
}

/// `x` clamped into `[lo, hi]` (`lo ≤ hi`), by comparisons (f64::clamp also checks its
/// bounds); NaN stays NaN.
#[inline(always)]
fn clamp_into(x: f64, lo: f64, hi: f64) -> f64 {
    // (two selects, which compile to a max and a min, rather than nested branches)
    let x = if x < lo { lo } else { x };
    if x > hi {
        hi
    } else {
        x
    }
}

/// What one iteration of [`Bracketed`] found.
enum Next {
    /// The root.
    Root(f64),
    /// Evaluate at the new `x`.
    Continue,
    /// A non-finite residual: give up.
    Failed,
}

impl Bracketed {
    #[inline(always)]
    fn new(lo: f64, hi: f64, x0: f64, tol: f64) -> Self {
        Bracketed {
            x: clamp_into(x0, lo, hi),
            lo,
            hi,
            dx: hi - lo,
            dx_old: hi - lo,
            last_r: f64::NAN,
            tol,
        }
    }

    /// One iteration, given the residual `r` and its slope `dr` at `self.x`.
    #[inline(always)]
    fn update(&mut self, r: f64, dr: f64) -> Next {
        self.last_r = r;
        if !r.is_finite() || !dr.is_finite() {
            return Next::Failed;
        }
        let x = self.x;
        if r == 0.0 {
            return Next::Root(x);
        }
        if r < 0.0 {
            self.lo = x;
        } else {
            self.hi = x;
        }
        let (lo, hi, tol) = (self.lo, self.hi, self.tol);
        // Converged: the Newton correction is below tolerance (checked before the
        // bracket test, which a correction smaller than one ulp of x would fail).
        if dr > 0.0 && (r / dr).abs() <= tol {
            return Next::Root(clamp_into(x - r / dr, lo, hi));
        }
        let newton = x - r / dr;
        let use_newton =
            dr > 0.0 && newton > lo && newton < hi && (r / dr).abs() * 2.0 <= self.dx_old.abs();
        self.dx_old = self.dx;
        let x_new = if use_newton {
            self.dx = r / dr;
            newton
        } else {
            let mid = 0.5 * (lo + hi);
            self.dx = x - mid;
            mid
        };
        if hi - lo <= tol {
            return Next::Root(x_new);
        }
        self.x = x_new;
        Next::Continue
    }

    fn not_converged(&self, max_iter: u32) -> MuscleError {
        MuscleError::NotConverged {
            iterations: max_iter,
            bracket_m: self.hi - self.lo,
            residual_n: self.last_r,
        }
    }
}

/// The safeguarded Newton iteration of [`Bracketed`] from `x0` (clamped into the bracket)
/// until the Newton correction or the bracket is below `tol`, at most `max_iter` times.
#[inline]
fn solve_bracketed(
    mut g: impl FnMut(f64) -> (f64, f64),
    lo: f64,
    hi: f64,
    x0: f64,
    tol: f64,
    max_iter: u32,
) -> Result<f64, MuscleError> {
    let mut b = Bracketed::new(lo, hi, x0, tol);
    for _ in 0..max_iter {
        let (r, dr) = g(b.x);
        match b.update(r, dr) {
            Next::Root(x) => return Ok(x),
            Next::Continue => {}
            Next::Failed => break,
        }
    }
    Err(b.not_converged(max_iter))
}

/// One implicit step of muscle `p` from `state` over `dt` seconds, with the
/// musculotendon length `lmtu_next` (m) at the end of the step and excitation `stim`
/// (0–1) constant over it. See the [module docs](crate::implicit) for the scheme.
///
/// # Errors
/// [`MuscleError::OutOfRange`] / [`MuscleError::NotFinite`] for bad inputs (STIM outside
/// `[0, 1]`, ACT ≤ 0, LCE ≤ 0, dt ≤ 0, non-finite values) or a solution with LCE⁺ ≤ 0;
/// [`MuscleError::NotConverged`] if the solve does not meet the tolerance within
/// `opts.max_iter` iterations.
#[inline]
pub fn step_implicit(
    p: &MuscleParams,
    state: &MuscleState,
    lmtu_next: f64,
    stim: f64,
    dt: f64,
    opts: &ImplicitOptions,
) -> Result<StepOutput, MuscleError> {
    step_implicit_from_guess(p, state, lmtu_next, stim, dt, opts, state.lce)
}

/// [`step_implicit`] with a starting guess `lce_guess` (m) for LCE⁺, e.g. `LCE + VCE·dt`
/// with the previous step's VCE, which in a smooth simulation saves about two of the
/// five or so Newton iterations. The guess only affects the iteration count, not the
/// root (it is clamped into the bracket; a non-finite guess falls back to LCE).
///
/// # Errors
/// As [`step_implicit`].
pub fn step_implicit_from_guess(
    p: &MuscleParams,
    state: &MuscleState,
    lmtu_next: f64,
    stim: f64,
    dt: f64,
    opts: &ImplicitOptions,
    lce_guess: f64,
) -> Result<StepOutput, MuscleError> {
    check_step_inputs(state, lmtu_next, stim, dt)?;
    let u = effective_stim(stim, p.act_min());
    let act = activation_step_exact(u, state.act, p.c1(), p.c2(), dt);
    solve_step(p, state, act, lmtu_next, stim, dt, opts, lce_guess)
}

/// [`step_implicit`] for a simulation: the solve starts from
/// [`StepMemo::lce_guess`], and the activation decay factor is reused from
/// `memo` while the effective excitation and `dt` stay the same (the same bits as
/// [`step_implicit_from_guess`] with that guess). On success `memo` holds this step's VCE
/// for the next one. One [`StepMemo`] per muscle.
///
/// # Errors
/// As [`step_implicit`]; `memo` is unchanged by an error of the solve.
#[inline]
pub fn step_implicit_memo(
    p: &MuscleParams,
    state: &MuscleState,
    lmtu_next: f64,
    stim: f64,
    dt: f64,
    opts: &ImplicitOptions,
    memo: &mut StepMemo,
) -> Result<StepOutput, MuscleError> {
    check_step_inputs(state, lmtu_next, stim, dt)?;
    let u = effective_stim(stim, p.act_min());
    // activation_step_exact with the decay factor from the memo
    let decay = memo.decay(-(p.c1() * u + p.c2()) * dt);
    let act = u + (state.act - u) * decay;
    let out = solve_step(
        p,
        state,
        act,
        lmtu_next,
        stim,
        dt,
        opts,
        memo.lce_guess(state.lce, dt),
    )?;
    memo.push(out.vce);
    Ok(out)
}

/// The input checks of the step functions.
#[inline]
fn check_step_inputs(
    state: &MuscleState,
    lmtu_next: f64,
    stim: f64,
    dt: f64,
) -> Result<(), MuscleError> {
    check_inputs(state, lmtu_next, stim)?;
    finite("dt", dt)?;
    if dt <= 0.0 {
        return Err(MuscleError::OutOfRange {
            field: "dt",
            value: dt,
            expected: "> 0 s",
        });
    }
    Ok(())
}

/// The backward-Euler residual of one muscle over one step, `r(L) = F_CE − F_SEE` (N) with
/// ACT⁺ fixed, and `dr/dL` (N/m): the force-velocity relation of [`ForceVelocity`]
/// (concentric hyperbola continued below −vmax, eccentric hyperbola, its tangent line) at
/// `v = (L − LCE)/(dt·LCEOPT)` and `FISO(L)`, the force-length parabola and the SEE
/// spring, fused so that a concentric evaluation takes one division and an eccentric one
/// two. The eccentric constants are rewritten with `q = FISO + A*`: `D = κ·FISO/q`,
/// `C = (Fasympt − 1)·FISO·D`, `v_lin = ρ·D`, linear slope `k_per_q·q`
/// ([`MuscleParams::eccentric_shape`]); unit tests check it against [`ForceVelocity`].
#[derive(Clone, Copy)]
struct Residual<'p> {
    p: &'p MuscleParams,
    lce0: f64,
    inv_h: f64,
    lmtu_next: f64,
    /// ACT⁺·FMAX, N.
    scale: f64,
    /// AREL·AFACTOR(ACT⁺).
    a_base: f64,
}

impl Residual<'_> {
    /// `(f, ∂f/∂v, ∂f/∂FISO)` of the normalised force-velocity relation, as
    /// `ForceVelocity::partials`.
    #[inline(always)]
    fn force_velocity(&self, v: f64, phi: f64, beyond: bool) -> (f64, f64, f64) {
        let p = self.p;
        let (a, s) = if beyond {
            (self.a_base * phi, self.a_base)
        } else {
            (self.a_base, 0.0)
        };
        let b = p.brel();
        if v <= 0.0 {
            // concentric_force, its v and (total) FISO derivatives
            let inv = 1.0 / (b - v);
            (
                (phi * b + a * v) * inv,
                b * (a + phi) * inv * inv,
                (b + s * v) * inv,
            )
        } else {
            let e = p.eccentric_shape();
            let fasympt = p.spec().fasympt;
            let q = phi + a;
            let iq = 1.0 / q;
            let d = e.kappa * phi * iq;
            // total dD/dFISO = κ·(A* − FISO·dA*/dFISO)/q²
            let d_d = e.kappa * (a - phi * s) * iq * iq;
            let v_lin = e.rho * d;
            if v <= v_lin {
                // eccentric_force: FISO·Fasympt − C/(v + D)
                let c = e.fa1 * phi * d;
                let d_c = e.fa1 * (d + phi * d_d);
                let inv_vd = 1.0 / (v + d);
                let c_vd = c * inv_vd;
                (
                    fasympt * phi - c_vd,
                    c_vd * inv_vd,
                    fasympt - (d_c - c_vd * d_d) * inv_vd,
                )
            } else {
                // tangent line at v_lin
                let k = e.k_per_q * q;
                let dv = v - v_lin;
                (
                    e.lin_fasympt * phi + k * dv,
                    k,
                    e.lin_fasympt + e.k_per_q * (1.0 + s) * dv - k * e.rho * d_d,
                )
            }
        }
    }

    #[inline(always)]
    fn eval(&self, l: f64) -> (f64, f64) {
        let p = self.p;
        let (phi, phi_per_l) = p.fiso_at(l);
        let (f, f_v, f_phi) =
            self.force_velocity((l - self.lce0) * self.inv_h, phi, l > p.lce_opt());
        let lsee = self.lmtu_next - l;
        let (k_see, lslack) = (p.k_see(), p.lslack());
        let r = self.scale * f - see_force(k_see, lslack, lsee);
        let dr = self.scale * (f_v * self.inv_h + f_phi * phi_per_l)
            + see_force_slope(k_see, lslack, lsee);
        (r, dr)
    }
}

/// The residual and the bracket of one step's CE-length solve, given ACT⁺ (inputs
/// checked): at twice the largest unloaded speed (or more) the continued hyperbola gives
/// negative CE force, so r < 0; at the longer of LCE and LMTU⁺ − LSLACK the tendon is slack and the CE
/// is not shortening, so r > 0. `af` is AFACTOR(ACT⁺).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn setup_step<'p>(
    p: &'p MuscleParams,
    state: &MuscleState,
    act: f64,
    lmtu_next: f64,
    dt: f64,
    inv_dt: f64,
    opts: &ImplicitOptions,
    lce_guess: f64,
    af: f64,
) -> (Residual<'p>, Bracketed) {
    let lce_guess = if lce_guess.is_finite() {
        lce_guess
    } else {
        state.lce
    };
    let lce0 = state.lce;
    let h = dt * p.lce_opt();
    let res = Residual {
        p,
        lce0,
        inv_h: p.inv_lce_opt() * inv_dt,
        lmtu_next,
        scale: act * p.fmax(),
        a_base: p.arel() * af,
    };
    // the largest unloaded speed BREL/(AREL·AFACTOR), bounded by ṼCE(MAX) for ACT ≤ 1
    let vmax_top = if af >= 1.0 {
        p.spec().vmax_lceopt_per_s
    } else {
        p.brel() / res.a_base
    };
    let lo = lce0 - 2.0 * h * vmax_top;
    let slack_end = lmtu_next - p.lslack();
    let hi = if slack_end > lce0 { slack_end } else { lce0 };
    let b = Bracketed::new(lo, hi, lce_guess, opts.tol_lce_rel * p.lce_opt());
    (res, b)
}

/// The error of a step whose LCE⁺ is not positive.
#[cold]
fn lce_not_positive(lce: f64) -> MuscleError {
    MuscleError::OutOfRange {
        field: "lce",
        value: lce,
        expected: "> 0 after the step (musculotendon length too short)",
    }
}

/// The step's output once LCE⁺ is found.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn finish_step(
    p: &MuscleParams,
    state: &MuscleState,
    act: f64,
    lmtu_next: f64,
    stim: f64,
    dt: f64,
    inv_dt: f64,
    lce: f64,
    iterations: u32,
) -> Result<StepOutput, MuscleError> {
    if lce <= 0.0 {
        return Err(lce_not_positive(lce));
    }
    Ok(StepOutput {
        state: MuscleState { act, lce },
        vce: (lce - state.lce) * inv_dt,
        fce: see_force(p.k_see(), p.lslack(), lmtu_next - lce),
        fiso: p.fiso_at(lce).0,
        stim,
        dt,
        iterations,
    })
}

/// The CE-length solve of one step, given ACT⁺ (inputs checked).
#[allow(clippy::too_many_arguments)]
#[inline]
fn solve_step(
    p: &MuscleParams,
    state: &MuscleState,
    act: f64,
    lmtu_next: f64,
    stim: f64,
    dt: f64,
    opts: &ImplicitOptions,
    lce_guess: f64,
) -> Result<StepOutput, MuscleError> {
    let inv_dt = 1.0 / dt;
    let (res, mut b) = setup_step(
        p,
        state,
        act,
        lmtu_next,
        dt,
        inv_dt,
        opts,
        lce_guess,
        afactor(act),
    );
    for it in 1..=opts.max_iter {
        let (r, dr) = res.eval(b.x);
        match b.update(r, dr) {
            Next::Root(x) => return finish_step(p, state, act, lmtu_next, stim, dt, inv_dt, x, it),
            Next::Continue => {}
            Next::Failed => break,
        }
    }
    Err(b.not_converged(opts.max_iter))
}

/// [`step_implicit_memo`] for `N` muscles at once, with the same results bit for bit,
/// written to `out`: the solves advance in lockstep (every muscle's first residual, then
/// the second of those not yet converged, …), so that the muscles' independent arithmetic
/// overlaps instead of each solve waiting on its own chain of divisions. (A simulation
/// calls [`step_implicit_lanes`], which updates the states in place and writes VCE, FCE
/// and FISO to arrays.)
///
/// # Errors
/// `(i, error)` for a muscle `i` whose step fails (input checks first, then the solves;
/// the lowest such index), with the errors of [`step_implicit`]. On error no memo's
/// velocities change and `out` is unspecified.
#[allow(clippy::too_many_arguments)]
pub fn step_implicit_batch<const N: usize>(
    params: &[MuscleParams; N],
    states: &[MuscleState; N],
    lmtu_next: &[f64; N],
    stim: &[f64; N],
    dt: f64,
    opts: &ImplicitOptions,
    memos: &mut [StepMemo; N],
    out: &mut [StepOutput; N],
) -> Result<(), (usize, MuscleError)> {
    let mut next = *states;
    let mut lanes = LaneOutput::<N>::default();
    step_implicit_lanes(
        params, &mut next, lmtu_next, stim, dt, opts, memos, &mut lanes,
    )?;
    for i in 0..N {
        out[i] = StepOutput {
            state: next[i],
            vce: lanes.vce[i],
            fce: lanes.fce[i],
            fiso: lanes.fiso[i],
            stim: stim[i],
            dt,
            iterations: lanes.iterations[i],
        };
    }
    Ok(())
}

/// What [`step_implicit_lanes`] reports per muscle, as arrays (the fields of
/// [`StepOutput`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneOutput<const N: usize> {
    /// ACT⁺ (as in the new states).
    pub act: [f64; N],
    /// LCE⁺, m (as in the new states).
    pub lce: [f64; N],
    /// CE velocity over the step, m/s (negative while shortening).
    pub vce: [f64; N],
    /// CE force = SEE force at the end of the step, N.
    pub fce: [f64; N],
    /// FISO at LCE⁺.
    pub fiso: [f64; N],
    /// Solver iterations used.
    pub iterations: [u32; N],
}

impl<const N: usize> Default for LaneOutput<N> {
    fn default() -> Self {
        LaneOutput {
            act: [0.0; N],
            lce: [0.0; N],
            vce: [0.0; N],
            fce: [0.0; N],
            fiso: [0.0; N],
            iterations: [0; N],
        }
    }
}

/// [`step_implicit_batch`] for a simulation: `states` (ACT, LCE of the `N` muscles) are
/// advanced in place and ACT⁺, LCE⁺, VCE, FCE, FISO and the iteration counts written to
/// `out`, with
/// the same bits as [`step_implicit_memo`] muscle by muscle.
///
/// # Errors
/// As [`step_implicit_batch`]; on error `states` and the memos' velocities are unchanged
/// and `out` is unspecified.
#[allow(clippy::too_many_arguments)]
pub fn step_implicit_lanes<const N: usize>(
    params: &[MuscleParams; N],
    states: &mut [MuscleState; N],
    lmtu_next: &[f64; N],
    stim: &[f64; N],
    dt: f64,
    opts: &ImplicitOptions,
    memos: &mut [StepMemo; N],
    out: &mut LaneOutput<N>,
) -> Result<(), (usize, MuscleError)> {
    if N == 0 {
        return Ok(());
    }
    if !batch_inputs_ok(states, lmtu_next, stim, dt) {
        for i in 0..N {
            check_step_inputs(&states[i], lmtu_next[i], stim[i], dt).map_err(|e| (i, e))?;
        }
    }
    let inv_dt = 1.0 / dt;
    // per muscle: ACT⁺, ACT⁺·FMAX, AREL·AFACTOR(ACT⁺) and the bracket of the solve
    let mut act = [0.0; N];
    let mut scale = [0.0; N];
    let mut a_base = [0.0; N];
    // (placeholders, each overwritten below before it is used)
    let mut solves = [Bracketed::new(0.0, 0.0, 0.0, 0.0); N];
    for i in 0..N {
        let p = &params[i];
        let u = effective_stim(stim[i], p.act_min());
        let decay = memos[i].decay(-(p.c1() * u + p.c2()) * dt);
        act[i] = u + (states[i].act - u) * decay;
    }
    let mut af = [0.0; N];
    afactor_lanes(&act, &mut af);
    for i in 0..N {
        let p = &params[i];
        let guess = memos[i].lce_guess(states[i].lce, dt);
        let (res, b) = setup_step(
            p,
            &states[i],
            act[i],
            lmtu_next[i],
            dt,
            inv_dt,
            opts,
            guess,
            af[i],
        );
        scale[i] = res.scale;
        a_base[i] = res.a_base;
        solves[i] = b;
    }
    let residual = |i: usize| Residual {
        p: &params[i],
        lce0: states[i].lce,
        inv_h: params[i].inv_lce_opt() * inv_dt,
        lmtu_next: lmtu_next[i],
        scale: scale[i],
        a_base: a_base[i],
    };
    // per muscle: the iteration that found the root (0: none yet); the first iteration
    // evaluates every muscle, the later ones those still running (ascending)
    let mut lce = [0.0; N];
    let found = &mut out.iterations;
    let mut running = [0usize; N];
    let mut n_running = 0;
    if opts.max_iter >= 1 {
        for i in 0..N {
            let b = &mut solves[i];
            let (r, dr) = residual(i).eval(b.x);
            found[i] = 0;
            match b.update(r, dr) {
                Next::Root(x) => {
                    lce[i] = x;
                    found[i] = 1;
                }
                Next::Continue => {
                    running[n_running] = i;
                    n_running += 1;
                }
                Next::Failed => return Err((i, b.not_converged(opts.max_iter))),
            }
        }
    } else {
        *found = [0; N];
    }
    for it in 2..=opts.max_iter {
        if n_running == 0 {
            break;
        }
        let mut kept = 0;
        for k in 0..n_running {
            let i = running[k];
            let b = &mut solves[i];
            let (r, dr) = residual(i).eval(b.x);
            match b.update(r, dr) {
                Next::Root(x) => {
                    lce[i] = x;
                    found[i] = it;
                }
                Next::Continue => {
                    running[kept] = i;
                    kept += 1;
                }
                Next::Failed => return Err((i, b.not_converged(opts.max_iter))),
            }
        }
        n_running = kept;
    }
    // (the smallest LCE⁺ decides whether any is ≤ 0; an unconverged muscle's is 0)
    let mut min_lce = f64::INFINITY;
    for &l in &lce {
        min_lce = if l < min_lce { l } else { min_lce };
    }
    if n_running > 0 || min_lce <= 0.0 {
        let i = (0..N)
            .find(|&i| found[i] == 0 || lce[i] <= 0.0)
            .unwrap_or(0);
        return Err((
            i,
            if found[i] == 0 {
                solves[i].not_converged(opts.max_iter)
            } else {
                lce_not_positive(lce[i])
            },
        ));
    }
    for i in 0..N {
        let p = &params[i];
        out.vce[i] = (lce[i] - states[i].lce) * inv_dt;
        out.fce[i] = see_force(p.k_see(), p.lslack(), lmtu_next[i] - lce[i]);
        out.fiso[i] = p.fiso_at(lce[i]).0;
        states[i] = MuscleState {
            act: act[i],
            lce: lce[i],
        };
        out.act[i] = act[i];
        out.lce[i] = lce[i];
        memos[i].push(out.vce[i]);
    }
    Ok(())
}

/// Whether [`check_step_inputs`] passes for every muscle, by reductions instead of one
/// test per value (the detailed checks, which name the error, run only when this fails):
/// a finite sum means every term is finite (an infinity or NaN makes it infinite or NaN;
/// an overflow of finite terms only sends the batch to the detailed checks), and then
/// the smallest ACT and LCE must be > 0 and STIM within [0, 1].
#[inline(always)]
fn batch_inputs_ok<const N: usize>(
    states: &[MuscleState; N],
    lmtu_next: &[f64; N],
    stim: &[f64; N],
    dt: f64,
) -> bool {
    let (mut sum_act, mut sum_lce, mut sum_lmtu, mut sum_stim) = (0.0, 0.0, 0.0, 0.0);
    let (mut min_act, mut min_lce) = (f64::INFINITY, f64::INFINITY);
    // (starting from 0, which is within [0, 1], changes neither test)
    let (mut min_stim, mut max_stim) = (0.0f64, 0.0f64);
    for i in 0..N {
        let s = &states[i];
        sum_act += s.act;
        sum_lce += s.lce;
        sum_lmtu += lmtu_next[i];
        sum_stim += stim[i];
        // (comparisons rather than f64::min/max: a NaN is caught by the sums)
        min_act = if s.act < min_act { s.act } else { min_act };
        min_lce = if s.lce < min_lce { s.lce } else { min_lce };
        min_stim = if stim[i] < min_stim {
            stim[i]
        } else {
            min_stim
        };
        max_stim = if stim[i] > max_stim {
            stim[i]
        } else {
            max_stim
        };
    }
    (sum_act + sum_lce + sum_lmtu + sum_stim + dt).is_finite()
        && min_act > 0.0
        && min_lce > 0.0
        && min_stim >= 0.0
        && max_stim <= 1.0
        && dt > 0.0
}

/// LCE of the isometric equilibrium (see [`MuscleState::isometric`]).
pub(crate) fn isometric_lce(p: &MuscleParams, lmtu: f64, act: f64) -> Result<f64, MuscleError> {
    check_inputs(
        &MuscleState {
            act,
            lce: p.lce_opt(),
        },
        lmtu,
        0.0,
    )?;
    let s = p.spec();
    let (k_see, lslack) = (p.k_see(), p.lslack());
    let scale = act * p.fmax();
    // r(L) = ACT·FMAX·FISO(L) − F_SEE(LMTU − L); r(hi) ≥ 0 with the tendon slack.
    let residual = |l: f64| -> (f64, f64) {
        let (phi, phi_per_l) = p.fiso_at(l);
        let lsee = lmtu - l;
        (
            scale * phi - see_force(k_see, lslack, lsee),
            scale * phi_per_l + see_force_slope(k_see, lslack, lsee),
        )
    };
    let hi = lmtu - lslack;
    let lo = 1e-6 * s.lce_opt_m;
    if hi <= lo || residual(lo).0 >= 0.0 {
        return Err(MuscleError::OutOfRange {
            field: "lmtu",
            value: lmtu,
            expected: "long enough that the SEE is stretched at the isometric equilibrium",
        });
    }
    // Start at the slack-tendon end and work down: finds the longest root.
    let opts = ImplicitOptions::default();
    solve_bracketed(
        residual,
        lo,
        hi,
        hi,
        opts.tol_lce_rel * s.lce_opt_m,
        opts.max_iter,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::force_velocity::{a_star, ForceVelocity};
    use crate::presets::umb03_eight;

    /// The fused residual of the solver gives the values and partial derivatives of the
    /// reference [`ForceVelocity`] on every branch (concentric, continued concentric,
    /// eccentric hyperbola, linear continuation), on both sides of LCEOPT, for every UMB03
    /// muscle and a range of activations.
    #[test]
    fn fused_force_velocity_matches_the_reference_relation() {
        let set = umb03_eight().unwrap();
        let mut checked = [0usize; 4];
        for m in set.iter() {
            let p = &m.params;
            for &act in &[0.01, 0.2, 1.0] {
                let af = afactor(act);
                let res = Residual {
                    p,
                    lce0: p.lce_opt(),
                    inv_h: 1.0,
                    lmtu_next: 1.0,
                    scale: act * p.fmax(),
                    a_base: p.arel() * af,
                };
                for &lrel in &[0.6, 0.9, 1.0, 1.1, 1.4] {
                    let l = lrel * p.lce_opt();
                    let beyond = l > p.lce_opt();
                    let phi = p.fiso_at(l).0;
                    let a = a_star(p.arel(), af, phi, beyond);
                    let fv = ForceVelocity::new(
                        phi,
                        a,
                        if beyond { p.arel() * af } else { 0.0 },
                        p.brel(),
                        p.spec().fasympt,
                        p.spec().slopfac,
                        p.spec().ecc_linear_from,
                    );
                    let vmax = fv.unloaded_speed();
                    let vlin = fv.linear_from_velocity();
                    for &v in &[
                        -1.5 * vmax,
                        -0.5 * vmax,
                        -1e-3,
                        0.0,
                        1e-3,
                        0.5 * vlin,
                        0.999 * vlin,
                        1.001 * vlin,
                        3.0 * vlin + 2.0,
                    ] {
                        let want = fv.partials(v);
                        let got = res.force_velocity(v, phi, beyond);
                        let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * (1.0 + y.abs());
                        assert!(
                            close(got.0, want.0) && close(got.1, want.1) && close(got.2, want.2),
                            "{} act {act} lrel {lrel} v {v}: {got:?} vs {want:?}",
                            m.name
                        );
                        let branch = if v <= -vmax {
                            0
                        } else if v <= 0.0 {
                            1
                        } else if v <= vlin {
                            2
                        } else {
                            3
                        };
                        checked[branch] += 1;
                    }
                }
            }
        }
        assert!(checked.iter().all(|&n| n > 0), "{checked:?}");
    }
}
