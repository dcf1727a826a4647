//! The implicit step of `N` muscles at once (a simulation's muscles, every step), with the
//! same bits as [`step_implicit_memo`] muscle by muscle.
//!
//! [`MuscleLanes`] keeps the muscles' constants by constant (muscle `i` in lane `i`), so
//! that the work every muscle does every step runs as loops over the lanes:
//! 1. ACT⁺ of every muscle (the activation decay factor from its [`StepMemo`]), AFACTOR
//!    of all of them ([`afactor_lanes`]) and each solve's starting guess;
//! 2. **one loop** over the lanes: the bracket, the first residual and its slope at the
//!    guess, and whether the first Newton correction is already within the tolerance
//!    ([`narrow_and_test`]), as it is for most muscle-steps with the gait model's warm
//!    start and tolerance. Where the target's vectors hold four or more `f64`, every
//!    branch of the force-velocity relation is evaluated and the right one picked, so
//!    that the loop has no branches and runs in vector lanes ([`SELECT_FIRST`]);
//! 3. the safeguarded iteration of [`step_implicit`] for the muscles left, in lockstep
//!    (the second residual of each, then the third of those still running, …), so that
//!    their independent chains of divisions overlap;
//! 4. one loop for VCE, FCE and FISO of every muscle.

use crate::activation::effective_stim;
use crate::error::MuscleError;
use crate::force_velocity::afactor_lanes;
use crate::implicit::{
    check_step_inputs, lce_not_positive, narrow_and_test, setup_step, step_results, Bracketed,
    ImplicitOptions, Next, Residual, SolveConstants, StepMemo, StepOutput,
};
#[cfg(doc)]
use crate::implicit::{step_implicit, step_implicit_memo};
use crate::params::MuscleParams;
use crate::state::MuscleState;

/// Whether the first pass over the lanes evaluates every branch of the force-velocity
/// relation and picks the one each muscle is on (no branches: the loop is vectorised)
/// rather than only that one: where the target has vectors of four `f64` or more (AVX2,
/// AVX-512). With two lanes (SSE2, the x86-64 baseline) the extra arithmetic costs more
/// than the lanes save, and the loop stays scalar with branches. Either way the same
/// bits.
pub const SELECT_FIRST: bool = cfg!(any(target_feature = "avx2", target_feature = "avx512f"));

/// The parameters of `N` muscles, stepped together by [`MuscleLanes::step`] (built once,
/// e.g. when a model is loaded).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleLanes<const N: usize> {
    params: [MuscleParams; N],
    c: SolveArrays<N>,
}

/// [`SolveConstants`] of `N` muscles, one array per constant.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SolveArrays<const N: usize> {
    lce_opt: [f64; N],
    inv_lce_opt: [f64; N],
    inv_width: [f64; N],
    fiso_min: [f64; N],
    fmax: [f64; N],
    arel: [f64; N],
    brel: [f64; N],
    vmax: [f64; N],
    act_min: [f64; N],
    c1: [f64; N],
    c2: [f64; N],
    k_see: [f64; N],
    lslack: [f64; N],
    fasympt: [f64; N],
    kappa: [f64; N],
    fa1: [f64; N],
    rho: [f64; N],
    k_per_q: [f64; N],
    lin_fasympt: [f64; N],
}

impl<const N: usize> SolveArrays<N> {
    fn new(params: &[MuscleParams; N]) -> Self {
        let c = params.map(|p| SolveConstants::of(&p));
        SolveArrays {
            lce_opt: c.map(|c| c.lce_opt),
            inv_lce_opt: c.map(|c| c.inv_lce_opt),
            inv_width: c.map(|c| c.inv_width),
            fiso_min: c.map(|c| c.fiso_min),
            fmax: c.map(|c| c.fmax),
            arel: c.map(|c| c.arel),
            brel: c.map(|c| c.brel),
            vmax: c.map(|c| c.vmax),
            act_min: c.map(|c| c.act_min),
            c1: c.map(|c| c.c1),
            c2: c.map(|c| c.c2),
            k_see: c.map(|c| c.k_see),
            lslack: c.map(|c| c.lslack),
            fasympt: c.map(|c| c.fasympt),
            kappa: c.map(|c| c.kappa),
            fa1: c.map(|c| c.fa1),
            rho: c.map(|c| c.rho),
            k_per_q: c.map(|c| c.k_per_q),
            lin_fasympt: c.map(|c| c.lin_fasympt),
        }
    }

    #[inline(always)]
    fn get(&self, i: usize) -> SolveConstants {
        SolveConstants {
            lce_opt: self.lce_opt[i],
            inv_lce_opt: self.inv_lce_opt[i],
            inv_width: self.inv_width[i],
            fiso_min: self.fiso_min[i],
            fmax: self.fmax[i],
            arel: self.arel[i],
            brel: self.brel[i],
            vmax: self.vmax[i],
            act_min: self.act_min[i],
            c1: self.c1[i],
            c2: self.c2[i],
            k_see: self.k_see[i],
            lslack: self.lslack[i],
            fasympt: self.fasympt[i],
            kappa: self.kappa[i],
            fa1: self.fa1[i],
            rho: self.rho[i],
            k_per_q: self.k_per_q[i],
            lin_fasympt: self.lin_fasympt[i],
        }
    }
}

/// What [`MuscleLanes::step`] reports per muscle, as arrays (the fields of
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

impl<const N: usize> MuscleLanes<N> {
    /// The lanes of `params` (muscle `i` in lane `i`).
    pub fn new(params: [MuscleParams; N]) -> Self {
        MuscleLanes {
            c: SolveArrays::new(&params),
            params,
        }
    }

    /// The parameters of the muscles, by lane.
    #[inline]
    pub fn params(&self) -> &[MuscleParams; N] {
        &self.params
    }

    /// One implicit step of every muscle ([`step_implicit_memo`] for each, with the same
    /// bits): `states` (ACT, LCE) are advanced in place from their musculotendon lengths
    /// `lmtu_next` (m) at the end of the step and excitations `stim`, and ACT⁺, LCE⁺,
    /// VCE, FCE, FISO and the iteration counts written to `out`. One [`StepMemo`] per
    /// muscle.
    ///
    /// # Errors
    /// `(i, error)` for a muscle `i` whose step fails (input checks first, then the
    /// solves; the lowest such index), with the errors of [`step_implicit`]. On error
    /// `states` and the memos' velocities are unchanged and `out` is unspecified.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &self,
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
        let c = &self.c;
        let inv_dt = 1.0 / dt;
        // 1. ACT⁺, LCE at the start and the starting guess of each solve
        let (mut act, mut lce0, mut guess) = ([0.0; N], [0.0; N], [0.0; N]);
        for i in 0..N {
            let u = effective_stim(stim[i], c.act_min[i]);
            act[i] = memos[i].act_next(u, states[i].act, c.c1[i], c.c2[i], dt);
            lce0[i] = states[i].lce;
            guess[i] = memos[i].lce_guess(lce0[i], dt);
        }
        let mut af = [0.0; N];
        afactor_lanes(&act, &mut af);

        // 2. every muscle's bracket and first residual, and LCE⁺ of the muscles whose
        //    first Newton correction is within the tolerance (iteration 1)
        let (mut x, mut lo, mut hi, mut tol) = ([0.0; N], [0.0; N], [0.0; N], [0.0; N]);
        let (mut r, mut dr, mut scale, mut a_base) = ([0.0; N], [0.0; N], [0.0; N], [0.0; N]);
        let mut lce = [0.0; N];
        let found = &mut out.iterations;
        for i in 0..N {
            let (res, b) = setup_step(
                &c.get(i),
                lce0[i],
                act[i],
                lmtu_next[i],
                dt,
                inv_dt,
                opts.tol_lce_rel,
                guess[i],
                af[i],
            );
            let (ri, dri) = res.eval::<SELECT_FIRST>(b.x);
            let (_, _, root) = narrow_and_test(b.x, b.lo, b.hi, ri, dri, b.tol);
            let done = ri.is_finite() & dri.is_finite() & root.is_some();
            lce[i] = if done { root.unwrap_or(0.0) } else { 0.0 };
            found[i] = done as u32;
            (x[i], lo[i], hi[i], tol[i]) = (b.x, b.lo, b.hi, b.tol);
            (r[i], dr[i], scale[i], a_base[i]) = (ri, dri, res.scale, res.a_base);
        }
        if opts.max_iter == 0 {
            return Err((
                0,
                Bracketed::new(lo[0], hi[0], x[0], tol[0]).not_converged(0),
            ));
        }

        // 3. the others, in lockstep: `solves[k]` is the iteration of muscle `running[k]`
        let residual = |i: usize| Residual {
            k: c.get(i),
            lce0: lce0[i],
            inv_h: c.inv_lce_opt[i] * inv_dt,
            lmtu_next: lmtu_next[i],
            scale: scale[i],
            a_base: a_base[i],
        };
        let mut running = [0usize; N];
        let mut solves = [Bracketed::new(0.0, 0.0, 0.0, 0.0); N];
        let mut n_running = 0;
        for i in 0..N {
            if found[i] == 1 {
                continue;
            }
            // (the bracket of setup_step, with x already in it)
            let mut b = Bracketed::new(lo[i], hi[i], x[i], tol[i]);
            match b.update(r[i], dr[i]) {
                Next::Root(l) => {
                    lce[i] = l;
                    found[i] = 1;
                }
                Next::Continue => {
                    running[n_running] = i;
                    solves[n_running] = b;
                    n_running += 1;
                }
                Next::Failed => return Err((i, b.not_converged(opts.max_iter))),
            }
        }
        for it in 2..=opts.max_iter {
            if n_running == 0 {
                break;
            }
            let mut kept = 0;
            for k in 0..n_running {
                let i = running[k];
                let mut b = solves[k];
                let (ri, dri) = residual(i).eval::<false>(b.x);
                match b.update(ri, dri) {
                    Next::Root(l) => {
                        lce[i] = l;
                        found[i] = it;
                    }
                    Next::Continue => {
                        running[kept] = i;
                        solves[kept] = b;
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
            let error = match running[..n_running].iter().position(|&j| j == i) {
                Some(k) if found[i] == 0 => solves[k].not_converged(opts.max_iter),
                _ => lce_not_positive(lce[i]),
            };
            return Err((i, error));
        }

        // 4. what the step gives
        for i in 0..N {
            let (vce, fce, fiso) = step_results(&c.get(i), lce0[i], lmtu_next[i], inv_dt, lce[i]);
            (out.vce[i], out.fce[i], out.fiso[i]) = (vce, fce, fiso);
            (out.act[i], out.lce[i]) = (act[i], lce[i]);
        }
        for i in 0..N {
            states[i] = MuscleState {
                act: act[i],
                lce: lce[i],
            };
            memos[i].push(out.vce[i]);
        }
        Ok(())
    }
}

/// [`step_implicit_memo`] for `N` muscles at once, with the same results bit for bit,
/// written to `out` as [`StepOutput`]s ([`MuscleLanes::step`], for callers that step a
/// set of muscles now and then; a simulation keeps a [`MuscleLanes`]).
///
/// # Errors
/// As [`MuscleLanes::step`]; on error no memo's velocities change and `out` is
/// unspecified.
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
    MuscleLanes::new(*params).step(&mut next, lmtu_next, stim, dt, opts, memos, &mut lanes)?;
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
