//! The implicit (backward-Euler) update: stability, convergence, error reporting, and
//! work-energy bookkeeping.

use metab_energy::{rates, EnergyOptions};
use metab_muscle::see::{see_energy, see_force};
use metab_muscle::{
    derivative, step_implicit, step_implicit_batch, step_implicit_from_guess, step_implicit_memo,
    umb03_eight, ImplicitOptions, MuscleError, MuscleParams, MuscleState, StepMemo, StepOutput,
};

fn muscle(name: &str) -> MuscleParams {
    *umb03_eight().unwrap().get(name).unwrap()
}

fn f_see(p: &MuscleParams, lmtu: f64, lce: f64) -> f64 {
    see_force(p.k_see(), p.lslack(), lmtu - lce)
}

/// Glutei (short tendon, long fibres) at the minimum active state, tendon suddenly
/// stretched to 0.2·FMAX at fixed LMTU. The stiff case of numerics.md: explicit Euler at
/// 2 ms throws LCE far past the solution, the implicit step relaxes monotonically onto
/// the isometric equilibrium and stays close to a fine reference solution.
#[test]
fn implicit_is_stable_at_2ms_for_glutei_at_act_min_where_explicit_euler_blows_up() {
    let p = muscle("glutei");
    let act = p.act_min();
    let lmtu = p.lce_opt() + 1.01 * p.lslack();
    let eq = MuscleState::isometric(&p, lmtu, act).unwrap();
    let f_eq = f_see(&p, lmtu, eq.lce);
    assert!(
        (f_eq - act * p.fmax() * 1.0).abs() < 0.01 * f_eq,
        "near LCEOPT: FISO ≈ 1"
    );
    let x0 = 0.2f64.sqrt() * p.spec().see_strain_at_fmax * p.lslack();
    let start = MuscleState::new(act, lmtu - p.lslack() - x0);
    assert!((f_see(&p, lmtu, start.lce) / p.fmax() - 0.2).abs() < 1e-9);

    let dt = 2e-3;
    let n = 25; // 50 ms
    let opts = ImplicitOptions::default();

    // Reference: the implicit step at dt = 2 µs (first order, error ~1e-3 of the 2 ms one).
    let fine = 1000;
    let mut reference = Vec::new();
    let mut s = start;
    for _ in 0..n {
        for _ in 0..fine {
            s = step_implicit(&p, &s, lmtu, act, dt / fine as f64, &opts)
                .unwrap()
                .state;
        }
        reference.push(f_see(&p, lmtu, s.lce));
    }

    let mut s_imp = start;
    let mut s_exp = start;
    let mut prev_f = f_see(&p, lmtu, start.lce);
    let mut max_exp_lce_jump: f64 = 0.0;
    for (i, f_ref) in reference.iter().enumerate() {
        let out = step_implicit(&p, &s_imp, lmtu, act, dt, &opts).unwrap();
        // Monotone relaxation from above onto the equilibrium, no overshoot.
        assert!(
            out.fce <= prev_f + 1e-9 && out.fce >= f_eq - 1e-6,
            "step {i}: {}",
            out.fce
        );
        assert!(out.vce >= 0.0, "the CE only yields");
        // Close to the reference: within 15 % of the initial excess force at worst.
        assert!(
            (out.fce - f_ref).abs() < 0.15 * (0.2 * p.fmax() - f_eq),
            "step {i}: {} vs {f_ref}",
            out.fce
        );
        prev_f = out.fce;
        s_imp = out.state;

        let d = derivative(&p, &s_exp, lmtu, act).unwrap();
        let next = MuscleState::new(s_exp.act + dt * d.act_dot, s_exp.lce + dt * d.lce_dot);
        max_exp_lce_jump = max_exp_lce_jump.max((next.lce - s_exp.lce).abs());
        s_exp = next;
    }
    assert!(
        (s_imp.lce - eq.lce).abs() < 1e-6 * p.lce_opt(),
        "ends isometric"
    );
    // Explicit Euler: one step moves LCE by more than LCEOPT itself (the true motion over
    // the whole transient is the 2.2 mm the tendon recoils), and 50 ms later it is still
    // far off.
    assert!((start.lce - eq.lce).abs() < 0.015 * p.lce_opt());
    assert!(max_exp_lce_jump > p.lce_opt(), "{max_exp_lce_jump}");
    assert!((s_exp.lce - eq.lce).abs() > 0.1 * p.lce_opt());
}

/// Musculotendon length sinusoid and an on/off excitation; the implicit solution
/// converges to the explicit (RK4, 1 µs) solution at first order as dt → 0.
#[test]
fn implicit_converges_to_the_explicit_solution_as_dt_shrinks() {
    for name in ["soleus", "glutei", "rectus_femoris"] {
        let p = muscle(name);
        let l0 = p.lce_opt() + 1.02 * p.lslack();
        let amp = 0.15 * p.lce_opt();
        let lmtu = |t: f64| l0 + amp * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
        let stim = |t: f64| if (0.05..0.25).contains(&t) { 0.8 } else { 0.05 };
        let t_end = 0.4;
        let start = MuscleState::isometric(&p, lmtu(0.0), 0.05).unwrap();

        // Reference: RK4 on the explicit derivative with LMTU(t) and STIM piecewise
        // constant on 0.25 ms intervals (the coarsest implicit grid below shares them).
        let h = 1e-6f64;
        let nref = (t_end / h).round() as usize;
        let mut s = start;
        let mut ref_force = Vec::new(); // at every 0.25 ms
        let every = (0.25e-3 / h).round() as usize;
        for i in 0..nref {
            let t = i as f64 * h;
            let u = stim((t / 0.25e-3).floor() * 0.25e-3 + 1e-7);
            let rate = |st: MuscleState, tt: f64| {
                let d = derivative(&p, &st, lmtu(tt), u).unwrap();
                (d.act_dot, d.lce_dot)
            };
            let add = |st: MuscleState, k: (f64, f64), c: f64| {
                MuscleState::new(st.act + c * k.0, st.lce + c * k.1)
            };
            let k1 = rate(s, t);
            let k2 = rate(add(s, k1, 0.5 * h), t + 0.5 * h);
            let k3 = rate(add(s, k2, 0.5 * h), t + 0.5 * h);
            let k4 = rate(add(s, k3, h), t + h);
            s = MuscleState::new(
                s.act + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
                s.lce + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
            );
            if (i + 1) % every == 0 {
                ref_force.push(f_see(&p, lmtu((i + 1) as f64 * h), s.lce));
            }
        }
        let peak = ref_force.iter().cloned().fold(0.0, f64::max);

        let mut errors = Vec::new();
        for dt in [2e-3f64, 1e-3, 0.5e-3, 0.25e-3] {
            let n = (t_end / dt).round() as usize;
            let stride = (dt / 0.25e-3).round() as usize;
            let mut s = start;
            let mut err: f64 = 0.0;
            for i in 0..n {
                let t = i as f64 * dt;
                // STIM over [t, t + dt]: piecewise constant on the 0.25 ms grid; a
                // coarse step sees the value at its start (both change on the 2 ms grid).
                let out = step_implicit(
                    &p,
                    &s,
                    lmtu(t + dt),
                    stim(t + 1e-7),
                    dt,
                    &ImplicitOptions::default(),
                )
                .unwrap();
                s = out.state;
                err = err.max((out.fce - ref_force[(i + 1) * stride - 1]).abs());
            }
            errors.push(err / peak);
        }
        // First order: each halving of dt roughly halves the error.
        for w in errors.windows(2) {
            let ratio = w[1] / w[0];
            assert!((0.3..0.7).contains(&ratio), "{name}: errors {errors:?}");
        }
        assert!(errors[3] < 0.01, "{name}: {errors:?}");
    }
}

#[test]
fn non_convergence_and_bad_inputs_are_errors() {
    let p = muscle("glutei");
    let lmtu = p.lce_opt() + 1.01 * p.lslack();
    let x0 = 0.2f64.sqrt() * 0.04 * p.lslack();
    let s = MuscleState::new(p.act_min(), lmtu - p.lslack() - x0);
    let tight = ImplicitOptions {
        max_iter: 2,
        ..ImplicitOptions::default()
    };
    match step_implicit(&p, &s, lmtu, 0.01, 2e-3, &tight) {
        Err(MuscleError::NotConverged {
            iterations,
            bracket_m,
            residual_n,
        }) => {
            assert_eq!(iterations, 2);
            assert!(bracket_m > 0.0 && residual_n.is_finite());
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
    let opts = ImplicitOptions::default();
    assert!(step_implicit(&p, &s, lmtu, 0.01, 0.0, &opts).is_err());
    assert!(step_implicit(&p, &s, lmtu, 0.01, -1e-3, &opts).is_err());
    assert!(step_implicit(&p, &s, lmtu, 0.01, f64::NAN, &opts).is_err());
    assert!(step_implicit(&p, &s, f64::INFINITY, 0.01, 1e-3, &opts).is_err());
    assert!(step_implicit(&p, &s, lmtu, 2.0, 1e-3, &opts).is_err());
    assert!(step_implicit(&p, &MuscleState::new(0.0, 0.2), lmtu, 0.5, 1e-3, &opts).is_err());
    // A slack tendon for 100 s: the CE shortens, ever slower as FISO falls to its floor,
    // and LCE stays positive.
    let long = step_implicit(&p, &s, -1.0, 0.5, 100.0, &opts).unwrap();
    assert!(long.state.lce > 0.0 && long.state.lce < s.lce && long.fce == 0.0);
    assert!(MuscleState::isometric(&p, 0.5 * p.lslack(), 0.5).is_err());
}

/// With a slack tendon the CE shortens at its unloaded speed at the new length.
#[test]
fn slack_tendon_gives_unloaded_shortening() {
    let p = muscle("vasti");
    for lrel in [0.8, 1.0, 1.2] {
        let s = MuscleState::new(1.0, lrel * p.lce_opt());
        let out = step_implicit(
            &p,
            &s,
            0.5 * p.lslack(),
            1.0,
            1e-3,
            &ImplicitOptions::default(),
        )
        .unwrap();
        assert_eq!(out.fce, 0.0);
        let lrel_new = out.state.lce / p.lce_opt();
        let expected = 12.0 * if lrel_new < 1.0 { out.fiso } else { 1.0 };
        assert!(
            (-out.vce / p.lce_opt() - expected).abs() < 1e-6,
            "lrel {lrel}: {} vs {expected}",
            -out.vce / p.lce_opt()
        );
    }
}

/// Work bookkeeping with the same discretisation as the update: the CE work of a step is
/// −FCE·VCE·dt with the step's own VCE and FCE, the energy model's work rate integrates
/// to the same, and over a stretch-shorten cycle the CE work equals the work the MTU does
/// on its ends plus the change of SEE elastic energy, up to a first-order error.
#[test]
fn ce_work_matches_mtu_work_and_see_energy() {
    let p = muscle("soleus");
    let l0 = p.lce_opt() + 1.02 * p.lslack();
    let lmtu = |t: f64| l0 + 0.2 * p.lce_opt() * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
    let stim = |t: f64| if (0.1..0.3).contains(&t) { 1.0 } else { 0.02 };
    let energy = p.energy_params();
    let opts = EnergyOptions::aerobic();
    let mut mismatch = Vec::new();
    for dt in [2e-3f64, 1e-3, 0.5e-3] {
        let start = MuscleState::isometric(&p, lmtu(0.0), 0.02).unwrap();
        let mut s = start;
        let (mut w_ce, mut w_rate, mut w_on_ends, mut scale) = (0.0, 0.0, 0.0, 0.0);
        let n = (0.5 / dt).round() as usize;
        for i in 0..n {
            let t = i as f64 * dt;
            let out = step_implicit(
                &p,
                &s,
                lmtu(t + dt),
                stim(t),
                dt,
                &ImplicitOptions::default(),
            )
            .unwrap();
            assert_eq!(out.ce_work(), -out.fce * out.vce * dt);
            // The step's VCE is the state update.
            assert!(((out.state.lce - s.lce) / dt - out.vce).abs() < 1e-12);
            // FCE is the SEE force at the end of the step.
            assert_eq!(out.fce, f_see(&p, lmtu(t + dt), out.state.lce));
            let es = out.energy_state(&p);
            es.validate().unwrap();
            let r = rates(&energy, &opts, &es);
            w_rate += r.work_rate * energy.mass_kg() * dt;
            w_ce += out.ce_work();
            // Work done by the MTU on its ends (positive when it shortens under load).
            w_on_ends += -out.fce * (lmtu(t + dt) - lmtu(t));
            scale += out.ce_work().abs();
            s = out.state;
        }
        assert!(
            (w_rate - w_ce).abs() < 1e-9 * scale,
            "energy model work = CE work"
        );
        let d_see = see_energy(p.k_see(), p.lslack(), lmtu(n as f64 * dt) - s.lce)
            - see_energy(p.k_see(), p.lslack(), lmtu(0.0) - start.lce);
        mismatch.push((w_ce - (w_on_ends + d_see)).abs() / scale);
    }
    for w in mismatch.windows(2) {
        assert!(w[1] < 0.7 * w[0], "first-order convergence {mismatch:?}");
    }
    assert!(mismatch[2] < 0.02, "{mismatch:?}");
}

/// A starting guess changes the iteration count only: the same roots, fewer iterations
/// in a smooth run, and a non-finite guess falls back to LCE.
#[test]
fn guess_changes_iterations_not_roots() {
    let p = muscle("hamstrings");
    let opts = ImplicitOptions::default();
    let dt = 1e-3;
    let l0 = p.lce_opt() + 1.02 * p.lslack();
    let mut s = MuscleState::isometric(&p, l0, 0.05).unwrap();
    let mut vce = 0.0;
    let (mut it_plain, mut it_guess) = (0, 0);
    for k in 0..1000 {
        let t = (k + 1) as f64 * dt;
        let lmtu = l0 + 0.15 * p.lce_opt() * (2.0 * std::f64::consts::PI * 1.5 * t).sin();
        let stim = if (t * 1.5).fract() < 0.4 { 0.7 } else { 0.02 };
        let plain = step_implicit(&p, &s, lmtu, stim, dt, &opts).unwrap();
        let guessed =
            step_implicit_from_guess(&p, &s, lmtu, stim, dt, &opts, s.lce + vce * dt).unwrap();
        let nan = step_implicit_from_guess(&p, &s, lmtu, stim, dt, &opts, f64::NAN).unwrap();
        assert!((plain.state.lce - guessed.state.lce).abs() < 1e-9 * p.lce_opt());
        assert_eq!(nan, plain);
        it_plain += plain.iterations;
        it_guess += guessed.iterations;
        s = plain.state;
        vce = plain.vce;
    }
    assert!(it_guess < it_plain, "{it_guess} vs {it_plain}");
}

/// The isometric initialiser solves F_SEE = ACT·FISO·FMAX, and for these muscles that
/// equation has a single root in (0, LMTU − LSLACK] (scanned on a fine grid).
#[test]
fn isometric_equilibrium_is_the_single_root() {
    for m in umb03_eight().unwrap().iter() {
        let p = &m.params;
        for act in [0.01, 0.3, 1.0] {
            for k in 0..=10 {
                let lmtu = p.lslack() * 1.005 + p.lce_opt() * (0.5 + 0.1 * k as f64);
                let eq = MuscleState::isometric(p, lmtu, act).unwrap();
                let d = derivative(p, &eq, lmtu, act).unwrap();
                assert!(
                    d.lce_dot.abs() < 1e-6 * p.lce_opt(),
                    "{}: {}",
                    m.name,
                    d.lce_dot
                );
                let g = |l: f64| act * p.fmax() * p.fiso_at(l).0 - f_see(p, lmtu, l);
                let hi = lmtu - p.lslack();
                let n = 20_000;
                let mut roots = 0;
                let mut prev = g(1e-6 * p.lce_opt());
                for i in 1..=n {
                    let cur =
                        g(1e-6 * p.lce_opt() + (hi - 1e-6 * p.lce_opt()) * i as f64 / n as f64);
                    if (prev < 0.0) != (cur < 0.0) {
                        roots += 1;
                    }
                    prev = cur;
                }
                assert_eq!(roots, 1, "{} act {act} lmtu {lmtu}", m.name);
            }
        }
    }
}

/// A tolerance on the last Newton correction that a warm-started solve usually meets after
/// one or two residual evaluations (the gait model's, `metab_gait::GaitOptions`).
fn loose() -> ImplicitOptions {
    ImplicitOptions {
        tol_lce_rel: 1e-6,
        ..ImplicitOptions::default()
    }
}

/// The memo path is `step_implicit_from_guess` with the guess
/// `LCE + (4·(VCE + VCE_prev2) − 6·VCE_prev − VCE_prev3)·dt` of the last four steps, bit
/// for bit (the cached activation decay factor included).
#[test]
fn memo_steps_equal_guessed_steps_bit_for_bit() {
    let p = muscle("gastrocnemius");
    let dt = 2e-3;
    let l0 = p.lce_opt() + 1.02 * p.lslack();
    for opts in [ImplicitOptions::default(), loose()] {
        let mut s = MuscleState::isometric(&p, l0, 0.05).unwrap();
        let mut memo = StepMemo::default();
        let (mut vce, mut vce_prev, mut vce_prev2, mut vce_prev3) = (0.0, 0.0, 0.0, 0.0);
        for k in 0..500 {
            let t = (k + 1) as f64 * dt;
            let lmtu = l0 + 0.15 * p.lce_opt() * (2.0 * std::f64::consts::PI * 1.5 * t).sin();
            let stim = if (t * 1.5).fract() < 0.4 { 0.7 } else { 0.02 };
            let a = step_implicit_memo(&p, &s, lmtu, stim, dt, &opts, &mut memo).unwrap();
            let guess = s.lce + (4.0 * (vce + vce_prev2) - 6.0 * vce_prev - vce_prev3) * dt;
            let b = step_implicit_from_guess(&p, &s, lmtu, stim, dt, &opts, guess).unwrap();
            assert_eq!(a, b, "step {k}");
            assert_eq!(
                (memo.vce, memo.vce_prev, memo.vce_prev2, memo.vce_prev3),
                (a.vce, vce, vce_prev, vce_prev2)
            );
            s = a.state;
            vce_prev3 = vce_prev2;
            vce_prev2 = vce_prev;
            vce_prev = vce;
            vce = a.vce;
        }
    }
    assert_eq!(StepMemo::with_vce(0.3).vce_prev, 0.3);
    assert_eq!(StepMemo::with_vce(0.3).vce_prev2, 0.3);
    assert_eq!(StepMemo::with_vce(0.3).vce_prev3, 0.3);
}

/// The stiff case of numerics.md (glutei at ACT_min, tendon suddenly at 0.2·FMAX,
/// dt = 2 ms) with the warm-started solve at the loose tolerance: the same criteria as
/// the default solve (monotone relaxation without overshoot, within 15 % of the initial
/// excess force of a fine reference, isometric at the end), and the same forces as the
/// default solve to within 1e-5 of the initial excess force.
#[test]
fn loose_tolerance_warm_start_keeps_the_stiff_case() {
    let p = muscle("glutei");
    let act = p.act_min();
    let lmtu = p.lce_opt() + 1.01 * p.lslack();
    let eq = MuscleState::isometric(&p, lmtu, act).unwrap();
    let f_eq = f_see(&p, lmtu, eq.lce);
    let x0 = 0.2f64.sqrt() * p.spec().see_strain_at_fmax * p.lslack();
    let start = MuscleState::new(act, lmtu - p.lslack() - x0);
    let dt = 2e-3;
    let fine = 1000;
    let tight = ImplicitOptions::default();
    let mut s_ref = start;
    let (mut s, mut s_tight) = (start, start);
    let (mut memo, mut memo_tight) = (StepMemo::default(), StepMemo::default());
    let mut prev_f = f_see(&p, lmtu, start.lce);
    let (mut worst, mut diff, mut evals): (f64, f64, u32) = (0.0, 0.0, 0);
    for i in 0..25 {
        for _ in 0..fine {
            s_ref = step_implicit(&p, &s_ref, lmtu, act, dt / fine as f64, &tight)
                .unwrap()
                .state;
        }
        let f_ref = f_see(&p, lmtu, s_ref.lce);
        let out = step_implicit_memo(&p, &s, lmtu, act, dt, &loose(), &mut memo).unwrap();
        let out_tight =
            step_implicit_memo(&p, &s_tight, lmtu, act, dt, &tight, &mut memo_tight).unwrap();
        assert!(
            out.fce <= prev_f + 1e-9 && out.fce >= f_eq - 1e-6,
            "step {i}: {}",
            out.fce
        );
        assert!(out.vce >= 0.0, "the CE only yields");
        worst = worst.max((out.fce - f_ref).abs() / (0.2 * p.fmax() - f_eq));
        diff = diff.max((out.fce - out_tight.fce).abs() / (0.2 * p.fmax() - f_eq));
        evals += out.iterations;
        prev_f = out.fce;
        s = out.state;
        s_tight = out_tight.state;
    }
    println!("loose tolerance: worst error {worst:.3} of the excess, |F - F(tight)| <= {diff:.1e} of it, {evals} residuals in 25 steps");
    assert!(worst < 0.15, "{worst}");
    assert!(diff < 1e-5, "{diff}");
    assert!(
        (s.lce - eq.lce).abs() < 1e-6 * p.lce_opt(),
        "ends isometric"
    );
}

/// Sinusoidal LMTU and on/off excitation: the warm-started solve at the loose tolerance
/// converges at first order like the default solve, differs from it by far less than the
/// timestep error (below 0.1 % of it), and needs fewer residual evaluations.
#[test]
fn loose_tolerance_warm_start_matches_the_default_solve() {
    for name in ["soleus", "glutei", "rectus_femoris", "vasti", "hamstrings"] {
        let p = muscle(name);
        let l0 = p.lce_opt() + 1.02 * p.lslack();
        let amp = 0.15 * p.lce_opt();
        let lmtu = |t: f64| l0 + amp * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
        let stim = |t: f64| if (0.05..0.25).contains(&t) { 0.8 } else { 0.05 };
        let start = MuscleState::isometric(&p, lmtu(0.0), 0.05).unwrap();
        let run = |dt: f64, opts: &ImplicitOptions| {
            let n = (0.4 / dt).round() as usize;
            let mut s = start;
            let mut memo = StepMemo::default();
            let mut forces = Vec::with_capacity(n);
            let mut evals = 0;
            for i in 0..n {
                let t = i as f64 * dt;
                let out =
                    step_implicit_memo(&p, &s, lmtu(t + dt), stim(t + 1e-7), dt, opts, &mut memo)
                        .unwrap();
                forces.push(out.fce);
                evals += out.iterations;
                s = out.state;
            }
            (forces, evals)
        };
        // reference: the default solve at dt/16
        let (fine, _) = run(0.125e-3, &ImplicitOptions::default());
        let peak = fine.iter().cloned().fold(0.0, f64::max);
        let mut errors = Vec::new();
        for dt in [2e-3f64, 1e-3, 0.5e-3] {
            let stride = (dt / 0.125e-3).round() as usize;
            let (a, ea) = run(dt, &loose());
            let (b, eb) = run(dt, &ImplicitOptions::default());
            let mut err: f64 = 0.0;
            let mut diff: f64 = 0.0;
            for i in 0..a.len() {
                err = err.max((a[i] - fine[(i + 1) * stride - 1]).abs());
                diff = diff.max((a[i] - b[i]).abs());
            }
            println!(
                "{name} dt {dt}: error {:.2e} of peak, loose vs default {:.1e}, residuals {:.2} vs {:.2} per step",
                err / peak,
                diff / peak,
                ea as f64 / a.len() as f64,
                eb as f64 / b.len() as f64
            );
            assert!(
                diff < 1e-3 * err,
                "{name} dt {dt}: {diff} vs timestep error {err}"
            );
            assert!(ea < eb, "{name} dt {dt}: {ea} vs {eb} residuals");
            errors.push(err / peak);
        }
        for w in errors.windows(2) {
            let ratio = w[1] / w[0];
            assert!((0.3..0.75).contains(&ratio), "{name}: errors {errors:?}");
        }
    }
}

/// The lockstep batch gives the per-muscle memo steps bit for bit, and an error names the
/// failing muscle and leaves the memos' velocities alone.
#[test]
fn batch_equals_per_muscle_steps_bit_for_bit() {
    let set = umb03_eight().unwrap();
    let params: [MuscleParams; 8] = std::array::from_fn(|i| set.iter().nth(i).unwrap().params);
    let dt = 2e-3;
    let l0: [f64; 8] = std::array::from_fn(|i| params[i].lce_opt() + 1.02 * params[i].lslack());
    for opts in [ImplicitOptions::default(), loose()] {
        let mut s: [MuscleState; 8] =
            std::array::from_fn(|i| MuscleState::isometric(&params[i], l0[i], 0.05).unwrap());
        let mut s_seq = s;
        let mut memos = [StepMemo::default(); 8];
        let mut memos_seq = memos;
        for k in 0..400 {
            let t = (k + 1) as f64 * dt;
            let lmtu: [f64; 8] = std::array::from_fn(|i| {
                let w = 2.0 * std::f64::consts::PI * (1.0 + 0.2 * i as f64);
                l0[i] + 0.15 * params[i].lce_opt() * (w * t).sin()
            });
            let stim: [f64; 8] = std::array::from_fn(|i| {
                if ((t + 0.05 * i as f64) * 1.5).fract() < 0.4 {
                    0.7
                } else {
                    0.02
                }
            });
            let mut out = [StepOutput::default(); 8];
            step_implicit_batch(&params, &s, &lmtu, &stim, dt, &opts, &mut memos, &mut out)
                .unwrap();
            for i in 0..8 {
                let o = step_implicit_memo(
                    &params[i],
                    &s_seq[i],
                    lmtu[i],
                    stim[i],
                    dt,
                    &opts,
                    &mut memos_seq[i],
                )
                .unwrap();
                assert_eq!(out[i], o, "step {k} muscle {i}");
                s_seq[i] = o.state;
                s[i] = out[i].state;
            }
            assert_eq!(memos, memos_seq);
        }
        // a bad excitation in muscle 5
        let velocities =
            |m: &[StepMemo; 8]| m.map(|m| (m.vce, m.vce_prev, m.vce_prev2, m.vce_prev3));
        let before = velocities(&memos);
        let stim = [0.5, 0.5, 0.5, 0.5, 0.5, 1.5, 0.5, 0.5];
        let mut out = [StepOutput::default(); 8];
        match step_implicit_batch(&params, &s, &l0, &stim, dt, &opts, &mut memos, &mut out) {
            Err((5, MuscleError::OutOfRange { field: "stim", .. })) => {}
            other => panic!("expected the stim error of muscle 5, got {other:?}"),
        }
        assert_eq!(velocities(&memos), before);
        // an iteration budget of 1 is not enough for this step
        let tight = ImplicitOptions {
            max_iter: 1,
            ..opts
        };
        assert!(matches!(
            step_implicit_batch(&params, &s, &l0, &[0.5; 8], 2e-3, &tight, &mut memos, &mut out),
            Err((_, MuscleError::NotConverged { iterations: 1, .. }))
        ));
        assert_eq!(velocities(&memos), before);
    }
}

/// A bad input anywhere in the batch gives the error of the per-muscle step for the
/// lowest such muscle (the batch tests its inputs by reductions first).
#[test]
fn batch_input_errors_match_the_per_muscle_checks() {
    let set = umb03_eight().unwrap();
    let params: [MuscleParams; 8] = std::array::from_fn(|i| set.iter().nth(i).unwrap().params);
    let dt = 2e-3;
    let l0: [f64; 8] = std::array::from_fn(|i| params[i].lce_opt() + 1.02 * params[i].lslack());
    let s: [MuscleState; 8] =
        std::array::from_fn(|i| MuscleState::isometric(&params[i], l0[i], 0.05).unwrap());
    let opts = ImplicitOptions::default();
    let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -1e-3, 1.5];
    for which in 0..4 {
        for &x in &bad {
            for i in [0, 3, 7] {
                let (mut st, mut lmtu, mut stim) = (s, l0, [0.5; 8]);
                match which {
                    0 => st[i].act = x,
                    1 => st[i].lce = x,
                    2 => lmtu[i] = x,
                    _ => stim[i] = x,
                }
                let mut memo = StepMemo::default();
                let want =
                    step_implicit_memo(&params[i], &st[i], lmtu[i], stim[i], dt, &opts, &mut memo);
                let mut memos = [StepMemo::default(); 8];
                let mut out = [StepOutput::default(); 8];
                let got = step_implicit_batch(
                    &params, &st, &lmtu, &stim, dt, &opts, &mut memos, &mut out,
                );
                match (want, got) {
                    (Err(w), Err((j, g))) => {
                        assert_eq!((j, format!("{g:?}")), (i, format!("{w:?}")), "{which} {x}")
                    }
                    // valid for this input (e.g. a long LMTU or STIM 0): the batch too
                    (Ok(_), got) => assert!(got.is_ok(), "{which} {x} {i}: {got:?}"),
                    (Err(w), Ok(())) => panic!("{which} {x} {i}: batch passed, single gave {w}"),
                }
            }
        }
    }
    // a bad dt is reported for the first muscle
    let mut memos = [StepMemo::default(); 8];
    let mut out = [StepOutput::default(); 8];
    for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let got = step_implicit_batch(&params, &s, &l0, &[0.5; 8], dt, &opts, &mut memos, &mut out);
        assert!(matches!(got, Err((0, _))), "dt {dt}: {got:?}");
    }
}
