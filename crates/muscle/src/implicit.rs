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
use crate::force_velocity::afactor;
#[cfg(doc)]
use crate::force_velocity::ForceVelocity;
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
    pub(crate) fn push(&mut self, vce: f64) {
        self.vce_prev3 = self.vce_prev2;
        self.vce_prev2 = self.vce_prev;
        self.vce_prev = self.vce;
        self.vce = vce;
    }

    /// [`activation_step_exact`] from `act` at effective excitation `u` over `dt` s, with
    /// the decay factor `exp(−(c1·u + c2)·dt)` from the cache ([`StepMemo::decay`]).
    #[inline(always)]
    pub(crate) fn act_next(&mut self, u: f64, act: f64, c1: f64, c2: f64, dt: f64) -> f64 {
        let decay = self.decay(-(c1 * u + c2) * dt);
        u + (act - u) * decay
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
    /// All zeros (a placeholder for [`crate::step_implicit_batch`]'s output).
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
pub(crate) struct Bracketed {
    pub x: f64,
    pub lo: f64,
    pub hi: f64,
    /// Last step and the one before (Numerical Recipes' rtsafe rule: take Newton only if
    /// it is less than half the step before last, else bisect).
    dx: f64,
    dx_old: f64,
    last_r: f64,
    pub tol: f64,
}

/// `x` clamped into `[lo, hi]` (`lo ≤ hi`), by comparisons (f64::clamp also checks its
/// bounds); NaN stays NaN.
#[inline(always)]
pub(crate) fn clamp_into(x: f64, lo: f64, hi: f64) -> f64 {
    // (two selects, which compile to a max and a min, rather than nested branches)
    let x = if x < lo { lo } else { x };
    if x > hi {
        hi
    } else {
        x
    }
}

/// The first part of an iteration of [`Bracketed`] at `x` in `[lo, hi]`, given a finite
/// residual `r` and slope `dr` there: the bracket narrowed by the sign of `r`, and the
/// root if `r` is 0 (`x`) or the Newton correction is within `tol` (that correction
/// applied, clamped into the narrowed bracket). Without branches, so that a loop over
/// muscles can take it for all of them at once.
#[inline(always)]
pub(crate) fn narrow_and_test(
    x: f64,
    lo: f64,
    hi: f64,
    r: f64,
    dr: f64,
    tol: f64,
) -> (f64, f64, Option<f64>) {
    let (lo, hi) = if r < 0.0 { (x, hi) } else { (lo, x) };
    // Converged: the Newton correction is below tolerance (checked before the
    // bracket test, which a correction smaller than one ulp of x would fail).
    let step = r / dr;
    let root = if r == 0.0 {
        Some(x)
    } else if dr > 0.0 && step.abs() <= tol {
        Some(clamp_into(x - step, lo, hi))
    } else {
        None
    };
    (lo, hi, root)
}

/// What one iteration of [`Bracketed`] found.
pub(crate) enum Next {
    /// The root.
    Root(f64),
    /// Evaluate at the new `x`.
    Continue,
    /// A non-finite residual: give up.
    Failed,
}

impl Bracketed {
    #[inline(always)]
    pub(crate) fn new(lo: f64, hi: f64, x0: f64, tol: f64) -> Self {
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
    pub(crate) fn update(&mut self, r: f64, dr: f64) -> Next {
        self.last_r = r;
        if !r.is_finite() || !dr.is_finite() {
            return Next::Failed;
        }
        let x = self.x;
        let (lo, hi, root) = narrow_and_test(x, self.lo, self.hi, r, dr, self.tol);
        if let Some(root) = root {
            return Next::Root(root);
        }
        self.lo = lo;
        self.hi = hi;
        let tol = self.tol;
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

    pub(crate) fn not_converged(&self, max_iter: u32) -> MuscleError {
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
    let act = memo.act_next(u, state.act, p.c1(), p.c2(), dt);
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
pub(crate) fn check_step_inputs(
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

/// The constants of one muscle that an implicit step uses, copied out of
/// [`MuscleParams`] (and, for `N` muscles at once, kept by constant in
/// [`crate::MuscleLanes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SolveConstants {
    pub lce_opt: f64,
    pub inv_lce_opt: f64,
    pub inv_width: f64,
    pub fiso_min: f64,
    pub fmax: f64,
    pub arel: f64,
    pub brel: f64,
    /// ṼCE(MAX), LCEOPT/s.
    pub vmax: f64,
    pub act_min: f64,
    pub c1: f64,
    pub c2: f64,
    pub k_see: f64,
    pub lslack: f64,
    pub fasympt: f64,
    /// [`MuscleParams::eccentric_shape`], by field.
    pub kappa: f64,
    pub fa1: f64,
    pub rho: f64,
    pub k_per_q: f64,
    pub lin_fasympt: f64,
}

impl SolveConstants {
    pub(crate) fn of(p: &MuscleParams) -> Self {
        let e = p.eccentric_shape();
        SolveConstants {
            lce_opt: p.lce_opt(),
            inv_lce_opt: p.inv_lce_opt(),
            inv_width: p.inv_width(),
            fiso_min: p.spec().fiso_min,
            fmax: p.fmax(),
            arel: p.arel(),
            brel: p.brel(),
            vmax: p.spec().vmax_lceopt_per_s,
            act_min: p.act_min(),
            c1: p.c1(),
            c2: p.c2(),
            k_see: p.k_see(),
            lslack: p.lslack(),
            fasympt: p.spec().fasympt,
            kappa: e.kappa,
            fa1: e.fa1,
            rho: e.rho,
            k_per_q: e.k_per_q,
            lin_fasympt: e.lin_fasympt,
        }
    }

    /// [`MuscleParams::fiso_at`].
    #[inline(always)]
    pub(crate) fn fiso_at(&self, lce: f64) -> (f64, f64) {
        crate::force_length::fiso_and_slope_at_length(
            lce,
            self.inv_lce_opt,
            self.inv_width,
            self.fiso_min,
        )
    }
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
pub(crate) struct Residual {
    pub k: SolveConstants,
    pub lce0: f64,
    pub inv_h: f64,
    pub lmtu_next: f64,
    /// ACT⁺·FMAX, N.
    pub scale: f64,
    /// AREL·AFACTOR(ACT⁺).
    pub a_base: f64,
}

/// `(f, ∂f/∂v, ∂f/∂FISO)` of one branch of the normalised force-velocity relation.
type Partials = (f64, f64, f64);

/// What the eccentric branches share: `q = FISO + A*`, `D`, its total FISO derivative and
/// `v_lin = ρ·D`.
#[derive(Clone, Copy)]
struct EccentricTerms {
    q: f64,
    d: f64,
    d_d: f64,
    v_lin: f64,
}

impl Residual {
    /// `(A*, dA*/dFISO)`: AREL·AFACTOR, times FISO beyond LCEOPT.
    #[inline(always)]
    fn a_star(&self, phi: f64, beyond: bool) -> (f64, f64) {
        if beyond {
            (self.a_base * phi, self.a_base)
        } else {
            (self.a_base, 0.0)
        }
    }

    /// The concentric hyperbola (continued below −vmax), its v and (total) FISO
    /// derivatives.
    #[inline(always)]
    fn concentric(&self, v: f64, phi: f64, a: f64, s: f64) -> Partials {
        let b = self.k.brel;
        let inv = 1.0 / (b - v);
        (
            (phi * b + a * v) * inv,
            b * (a + phi) * inv * inv,
            (b + s * v) * inv,
        )
    }

    #[inline(always)]
    fn eccentric_terms(&self, phi: f64, a: f64, s: f64) -> EccentricTerms {
        let k = &self.k;
        let q = phi + a;
        let iq = 1.0 / q;
        let d = k.kappa * phi * iq;
        // total dD/dFISO = κ·(A* − FISO·dA*/dFISO)/q²
        let d_d = k.kappa * (a - phi * s) * iq * iq;
        EccentricTerms {
            q,
            d,
            d_d,
            v_lin: k.rho * d,
        }
    }

    /// The eccentric hyperbola `FISO·Fasympt − C/(v + D)`.
    #[inline(always)]
    fn eccentric(&self, v: f64, phi: f64, e: &EccentricTerms) -> Partials {
        let k = &self.k;
        let c = k.fa1 * phi * e.d;
        let d_c = k.fa1 * (e.d + phi * e.d_d);
        let inv_vd = 1.0 / (v + e.d);
        let c_vd = c * inv_vd;
        (
            k.fasympt * phi - c_vd,
            c_vd * inv_vd,
            k.fasympt - (d_c - c_vd * e.d_d) * inv_vd,
        )
    }

    /// The eccentric hyperbola's tangent line at `v_lin`.
    #[inline(always)]
    fn eccentric_linear(&self, v: f64, phi: f64, s: f64, e: &EccentricTerms) -> Partials {
        let k = &self.k;
        let kq = k.k_per_q * e.q;
        let dv = v - e.v_lin;
        (
            k.lin_fasympt * phi + kq * dv,
            kq,
            k.lin_fasympt + k.k_per_q * (1.0 + s) * dv - kq * k.rho * e.d_d,
        )
    }

    /// `(f, ∂f/∂v, ∂f/∂FISO)` of the normalised force-velocity relation, as
    /// `ForceVelocity::partials`: only the branch that `v` is on is evaluated, or, with
    /// `SELECT`, every branch and then the one `v` is on picked (the same values; no
    /// branches, so that a loop over muscles runs in vector lanes).
    #[inline(always)]
    fn force_velocity<const SELECT: bool>(&self, v: f64, phi: f64, beyond: bool) -> Partials {
        let (a, s) = self.a_star(phi, beyond);
        if SELECT {
            let con = self.concentric(v, phi, a, s);
            let e = self.eccentric_terms(phi, a, s);
            let ecc = self.eccentric(v, phi, &e);
            let lin = self.eccentric_linear(v, phi, s, &e);
            let ecc = if v <= e.v_lin { ecc } else { lin };
            if v <= 0.0 {
                con
            } else {
                ecc
            }
        } else if v <= 0.0 {
            self.concentric(v, phi, a, s)
        } else {
            let e = self.eccentric_terms(phi, a, s);
            if v <= e.v_lin {
                self.eccentric(v, phi, &e)
            } else {
                self.eccentric_linear(v, phi, s, &e)
            }
        }
    }

    /// `(r, dr/dL)` at CE length `l` (m); `SELECT` as in [`Residual::force_velocity`].
    #[inline(always)]
    pub(crate) fn eval<const SELECT: bool>(&self, l: f64) -> (f64, f64) {
        let k = &self.k;
        let (phi, phi_per_l) = k.fiso_at(l);
        let (f, f_v, f_phi) =
            self.force_velocity::<SELECT>((l - self.lce0) * self.inv_h, phi, l > k.lce_opt);
        let lsee = self.lmtu_next - l;
        let r = self.scale * f - see_force(k.k_see, k.lslack, lsee);
        let dr = self.scale * (f_v * self.inv_h + f_phi * phi_per_l)
            + see_force_slope(k.k_see, k.lslack, lsee);
        (r, dr)
    }
}

/// The residual and the bracket of one step's CE-length solve, given ACT⁺ (inputs
/// checked): at twice the largest unloaded speed (or more) the continued hyperbola gives
/// negative CE force, so r < 0; at the longer of LCE and LMTU⁺ − LSLACK the tendon is
/// slack and the CE is not shortening, so r > 0. `lce0` is LCE at the start of the step,
/// `af` is AFACTOR(ACT⁺), `tol_rel` [`ImplicitOptions::tol_lce_rel`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn setup_step(
    k: &SolveConstants,
    lce0: f64,
    act: f64,
    lmtu_next: f64,
    dt: f64,
    inv_dt: f64,
    tol_rel: f64,
    lce_guess: f64,
    af: f64,
) -> (Residual, Bracketed) {
    let lce_guess = if lce_guess.is_finite() {
        lce_guess
    } else {
        lce0
    };
    let h = dt * k.lce_opt;
    let res = Residual {
        k: *k,
        lce0,
        inv_h: k.inv_lce_opt * inv_dt,
        lmtu_next,
        scale: act * k.fmax,
        a_base: k.arel * af,
    };
    // the largest unloaded speed BREL/(AREL·AFACTOR), bounded by ṼCE(MAX) for ACT ≤ 1
    let vmax_top = if af >= 1.0 {
        k.vmax
    } else {
        k.brel / res.a_base
    };
    let lo = lce0 - 2.0 * h * vmax_top;
    let slack_end = lmtu_next - k.lslack;
    let hi = if slack_end > lce0 { slack_end } else { lce0 };
    let b = Bracketed::new(lo, hi, lce_guess, tol_rel * k.lce_opt);
    (res, b)
}

/// The error of a step whose LCE⁺ is not positive.
#[cold]
pub(crate) fn lce_not_positive(lce: f64) -> MuscleError {
    MuscleError::OutOfRange {
        field: "lce",
        value: lce,
        expected: "> 0 after the step (musculotendon length too short)",
    }
}

/// CE velocity (m/s), FCE (N) and FISO once LCE⁺ (`lce`, m) is found, from LCE `lce0`
/// at the start of the step.
#[inline(always)]
pub(crate) fn step_results(
    k: &SolveConstants,
    lce0: f64,
    lmtu_next: f64,
    inv_dt: f64,
    lce: f64,
) -> (f64, f64, f64) {
    (
        (lce - lce0) * inv_dt,
        see_force(k.k_see, k.lslack, lmtu_next - lce),
        k.fiso_at(lce).0,
    )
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
    let k = SolveConstants::of(p);
    let inv_dt = 1.0 / dt;
    let (res, mut b) = setup_step(
        &k,
        state.lce,
        act,
        lmtu_next,
        dt,
        inv_dt,
        opts.tol_lce_rel,
        lce_guess,
        afactor(act),
    );
    for it in 1..=opts.max_iter {
        let (r, dr) = res.eval::<false>(b.x);
        match b.update(r, dr) {
            Next::Root(lce) => {
                if lce <= 0.0 {
                    return Err(lce_not_positive(lce));
                }
                let (vce, fce, fiso) = step_results(&k, state.lce, lmtu_next, inv_dt, lce);
                return Ok(StepOutput {
                    state: MuscleState { act, lce },
                    vce,
                    fce,
                    fiso,
                    stim,
                    dt,
                    iterations: it,
                });
            }
            Next::Continue => {}
            Next::Failed => break,
        }
    }
    Err(b.not_converged(opts.max_iter))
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
    /// muscle and a range of activations; evaluating every branch and picking one gives
    /// the same bits as evaluating only the one.
    #[test]
    fn fused_force_velocity_matches_the_reference_relation() {
        let set = umb03_eight().unwrap();
        let mut checked = [0usize; 4];
        for m in set.iter() {
            let p = &m.params;
            for &act in &[0.01, 0.2, 1.0] {
                let af = afactor(act);
                let res = Residual {
                    k: SolveConstants::of(p),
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
                        let got = res.force_velocity::<false>(v, phi, beyond);
                        // every branch evaluated and one picked: the same bits
                        let picked = res.force_velocity::<true>(v, phi, beyond);
                        assert_eq!(
                            [picked.0, picked.1, picked.2].map(f64::to_bits),
                            [got.0, got.1, got.2].map(f64::to_bits),
                            "{} act {act} lrel {lrel} v {v}",
                            m.name
                        );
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
