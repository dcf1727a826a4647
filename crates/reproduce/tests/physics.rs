//! Physics and bookkeeping of the experiments: identities that must hold whatever the
//! targets say, and the paper's qualitative findings about fibre type.

use metab_energy::{EnergyOptions, MUSCLE_DENSITY_KG_PER_M3, SPECIFIC_TENSION_PA};
use metab_reproduce::cyclic::{
    optimal_mtu_length, simulate, LengthCycle, RunSpec, Shape, StimPattern,
};
use metab_reproduce::{fig1, fig2, fig3, fig4};

fn set() -> metab_muscle::MuscleSet {
    metab_muscle::umb03_eight().expect("shipped muscles load")
}

fn fig1_of(name: &str) -> fig1::Fig1Muscle {
    fig1::isovelocity_shortening(set().get(name).unwrap(), &fig1::Fig1Protocol::default()).unwrap()
}

#[test]
fn fig1_curves_obey_their_definitions() {
    for name in ["soleus", "rectus_femoris", "vasti"] {
        let r = fig1_of(name);
        assert!((r.vmax_lceopt_per_s - 12.0).abs() < 1e-12);
        assert!(
            (r.force_rel[0] - 1.0).abs() < 1e-12,
            "isometric force is FMAX at LCEOPT"
        );
        assert!(
            r.force_rel.last().unwrap().abs() < 1e-12,
            "no force at vmax"
        );
        let n = r.v_over_vmax.len();
        for i in 0..n {
            // Mass-specific power = F·v/m = (F/FMAX)·(v/LCEOPT)·σ/ρ when m = FMAX/σ·ρ·LCEOPT.
            let v = r.v_over_vmax[i] * r.vmax_lceopt_per_s;
            let p = r.force_rel[i] * v * SPECIFIC_TENSION_PA / MUSCLE_DENSITY_KG_PER_M3;
            assert!((r.power_w_per_kg[i] - p).abs() < 1e-9 * p.max(1.0));
            // S scales every heat term, not the work: eff = w/(S·h + w).
            if i > 0 && i < n - 1 {
                let w = r.power_w_per_kg[i];
                let h = w / r.efficiency[i] - w;
                let e15 = w / (1.5 * h + w);
                assert!((r.efficiency_aerobic[i] - e15).abs() < 1e-12, "{name} {i}");
                assert!((r.total_rate_aerobic_w_per_kg[i] - (1.5 * h + w)).abs() < 1e-9);
            }
        }
        assert!(
            r.peak_efficiency_anaerobic >= r.efficiency.iter().copied().fold(0.0, f64::max) - 1e-12
        );
        assert!(r.peak_efficiency_alt_tension_anaerobic > r.peak_efficiency_anaerobic);
    }
}

/// UMB03 Discussion: rectus femoris has the greater mass-specific power, peaking at a
/// slightly higher speed; its energy rate is much higher at intermediate speeds but the
/// difference is greatly reduced at vmax; soleus' efficiency peak is sharper and at a
/// slower speed; peak efficiencies about the same.
#[test]
fn fig1_fibre_type_differences_follow_the_paper() {
    let (sol, rf) = (fig1_of("soleus"), fig1_of("rectus_femoris"));
    let argmax = |v: &[f64]| (0..v.len()).max_by(|&a, &b| v[a].total_cmp(&v[b])).unwrap();
    let (ps, pr) = (argmax(&sol.power_w_per_kg), argmax(&rf.power_w_per_kg));
    assert!(rf.power_w_per_kg[pr] > sol.power_w_per_kg[ps]);
    assert!(rf.v_over_vmax[pr] > sol.v_over_vmax[ps]);
    let mid = sol
        .v_over_vmax
        .iter()
        .position(|&x| (x - 0.4).abs() < 1e-9)
        .unwrap();
    let last = sol.v_over_vmax.len() - 1;
    // The difference (W/kg) is much smaller at vmax than at 0.4 vmax.
    let gap_mid = rf.total_rate_w_per_kg[mid] - sol.total_rate_w_per_kg[mid];
    let gap_vmax = rf.total_rate_w_per_kg[last] - sol.total_rate_w_per_kg[last];
    assert!(
        gap_mid > 100.0 && gap_vmax < 0.6 * gap_mid,
        "{gap_mid} {gap_vmax} W/kg"
    );
    assert!(sol.peak_v_over_vmax_anaerobic < rf.peak_v_over_vmax_anaerobic);
    assert!((sol.peak_efficiency_anaerobic - rf.peak_efficiency_anaerobic).abs() < 0.05);
}

#[test]
fn fig2_total_is_heat_minus_work_on_the_ce_and_work_exceeds_heat_when_fast() {
    let s = set();
    for name in ["soleus", "rectus_femoris"] {
        let r = fig2::isovelocity_lengthening(s.get(name).unwrap(), &fig2::Fig2Protocol::default())
            .unwrap();
        for i in 0..r.v_over_vmax.len() {
            let (w, h, t) = (r.work_j_per_kg[i], r.heat_j_per_kg[i], r.total_j_per_kg[i]);
            assert!((t - (h - w)).abs() < 1e-9 * w.abs().max(1.0), "{name} {i}");
            assert!(w > 0.0 && h > 0.0);
            if r.v_over_vmax[i] >= 0.2 {
                assert!(w > h, "{name}: work on the CE exceeds heat above 0.2 vmax");
            }
        }
        // Work over the stretch lies between the force at the end of the stretch (FISO
        // falls beyond LCEOPT) and the force at LCEOPT, times the stretch.
        let p = s.get(name).unwrap();
        let vmax = metab_reproduce::isovelocity::vmax_lceopt_per_s(p);
        for (i, &w) in r.work_j_per_kg.iter().enumerate() {
            let v = r.v_over_vmax[i] * vmax;
            let f_at = |l: f64| metab_reproduce::isovelocity::tetanic_state(p, l, v).fce;
            let per_kg = 0.1 * p.lce_opt() / p.mass_kg();
            let (lo, hi) = (f_at(1.1 * p.lce_opt()) * per_kg, f_at(p.lce_opt()) * per_kg);
            assert!(w > lo && w < hi, "{name} {i}: {lo} < {w} < {hi}");
        }
    }
}

fn soleus_cycle(steps: usize) -> metab_reproduce::cyclic::CycleRun {
    let s = set();
    let p = s.get("soleus").unwrap();
    let l0 = optimal_mtu_length(p);
    let length = LengthCycle {
        shape: Shape::Sine,
        mean_m: l0,
        amplitude_m: 0.015 * l0,
        freq_hz: 2.0,
        phase: 0.85,
    };
    let stim = StimPattern {
        period_s: 0.5,
        onset: 0.0,
        duty: 0.45,
        level: 1.0,
    };
    let spec = RunSpec {
        cycles: 3,
        steps_per_cycle: steps,
        analyse_from_cycle: 0,
        record: true,
    };
    simulate(
        p,
        &length,
        &stim,
        &[EnergyOptions::anaerobic(), EnergyOptions::aerobic()],
        &spec,
    )
    .unwrap()
}

#[test]
fn cyclic_run_conserves_energy_between_ce_see_and_driver() {
    let r = soleus_cycle(1000);
    // CE work = work delivered to the driver + energy left in the SEE.
    let gap = r.ce_work_j - r.mtu_work_j - r.see_energy_change_j;
    assert!(
        gap.abs() < 0.01 * r.ce_work_j.abs(),
        "gap {gap} J of {} J",
        r.ce_work_j
    );
    let tr = r.trace.as_ref().unwrap();
    assert_eq!(*tr.cum_ce_work_j.last().unwrap(), r.ce_work_j);
    assert_eq!(*tr.cum_heat_j[0].last().unwrap(), r.heat_j[0]);
    // S = 1.5 scales heat by 1.5 wherever the resting floor is not active.
    assert!((r.heat_j[1] / r.heat_j[0] - 1.5).abs() < 0.01);
    // The stimulus switches are steps of their own: STIM takes both values.
    assert!(tr.stim.contains(&1.0) && tr.stim.contains(&0.0));
}

#[test]
fn cyclic_run_converges_with_the_step_and_is_deterministic() {
    let (a, b) = (soleus_cycle(1000), soleus_cycle(4000));
    let eff = |r: &metab_reproduce::cyclic::CycleRun| r.ce_work_j / (r.heat_j[0] + r.ce_work_j);
    assert!(
        (eff(&a) - eff(&b)).abs() < 0.005,
        "{} vs {}",
        eff(&a),
        eff(&b)
    );
    assert!((a.ce_work_j - b.ce_work_j).abs() < 0.01 * b.ce_work_j.abs());
    assert_eq!(soleus_cycle(1000), a);
}

/// Barclay 1994 and Curtin & Woledge: for greatest power the excitation starts while the
/// muscle is still being stretched and ends during shortening; net efficiency is lower
/// with S = 1.5.
#[test]
fn fig3_optimal_timing_starts_during_stretch() {
    let s = set();
    let proto = fig3::Fig3Protocol::default();
    for (name, hz) in [("soleus", 2.0), ("rectus_femoris", 2.5)] {
        let r = fig3::cyclic_contractions(s.get(name).unwrap(), &proto, hz, name, false).unwrap();
        assert!(
            r.onset_phase > 0.5 && r.onset_phase < 1.0,
            "{name}: onset {}",
            r.onset_phase
        );
        assert!(
            r.offset_phase > 0.0 && r.offset_phase < 0.5,
            "{name}: offset {}",
            r.offset_phase
        );
        assert!(r.mean_power_w_per_kg > 0.0);
        assert!(r.net_efficiency_aerobic < r.net_efficiency_anaerobic);
        assert!(
            (r.mean_power_w_per_kg * 3.0 / hz - r.mtu_work_j_per_kg).abs()
                < 1e-9 * r.mtu_work_j_per_kg
        );
        assert!(r.evaluations > 24, "the grid plus Nelder-Mead ran");
    }
}

/// UMB03: for the same force, active state is lower in cyclic lengthening than in
/// shortening; submaximal eccentric cycles liberate net energy (S = 1.5).
#[test]
fn fig4_eccentric_needs_less_activation_for_the_same_force() {
    let proto = fig4::Fig4Protocol {
        speed_factors: Vec::new(),
        ..Default::default()
    };
    let r = fig4::run(&set(), &proto).unwrap();
    for i in 0..r.levels.len() {
        // Same STIM pattern shifted by half a cycle: the same mean ACT, more force.
        assert!((r.concentric.mean_act[i] - r.eccentric.mean_act[i]).abs() < 1e-9);
        assert!(r.eccentric.mean_force_rel[i] > r.concentric.mean_force_rel[i]);
        assert!(r.eccentric.energy_rate_w_per_kg[i] > 0.0);
        assert!(r.concentric.ce_power_w_per_kg[i] > 0.0 && r.eccentric.ce_power_w_per_kg[i] < 0.0);
    }
    assert!(r.concentric_slope > r.eccentric_slope && r.eccentric_slope > 0.0);
    assert!(r.r2.0 > 0.99);
    // The report's note: in lengthening the work done on the CE (negative slope) cancels
    // most of the extra heat; in shortening heat and work both rise with force.
    let (ch, cw) = fig4::heat_and_work_slopes(&r.concentric).unwrap();
    let (eh, ew) = fig4::heat_and_work_slopes(&r.eccentric).unwrap();
    assert!(ch > 0.0 && cw > 0.0, "concentric heat {ch}, work {cw}");
    assert!(
        eh > 0.0 && ew < 0.0 && eh + ew < 0.5 * eh,
        "eccentric heat {eh}, work {ew}"
    );
    assert!(((ch + cw) - r.concentric_slope).abs() < 1e-6 * r.concentric_slope);
    assert!(((eh + ew) - r.eccentric_slope).abs() < 1e-6 * r.eccentric_slope);
}

/// The report's Fig. 1 note: heat per kg does not depend on the specific tension and work
/// per kg scales with it, and S scales the heat only, so the peak efficiency moves exactly
/// as `fig1::rescaled_peak_efficiency` says (the peak's speed does not move).
#[test]
fn fig1_peak_efficiency_rescales_with_tension_and_aerobic_factor() {
    let proto = fig1::Fig1Protocol::default();
    let k = proto.alt_specific_tension_pa / SPECIFIC_TENSION_PA;
    let s = EnergyOptions::aerobic().aerobic_factor;
    for name in ["soleus", "rectus_femoris"] {
        let r = fig1_of(name);
        let e = r.peak_efficiency_anaerobic;
        let alt = fig1::rescaled_peak_efficiency(e, k, 1.0);
        let aer = fig1::rescaled_peak_efficiency(e, 1.0, s);
        assert!(
            (r.peak_efficiency_alt_tension_anaerobic - alt).abs() < 2e-3,
            "{name}: {alt}"
        );
        assert!(
            (r.peak_efficiency_aerobic - aer).abs() < 2e-3,
            "{name}: {aer}"
        );
        let w = r.peak_work_rate_w_per_kg;
        assert!(
            (w / (w + r.peak_heat_rate_w_per_kg) - e).abs() < 1e-9,
            "{name}"
        );
    }
}

#[test]
fn bad_protocol_settings_are_typed_errors() {
    let s = set();
    let p = s.get("soleus").unwrap();
    let bad = fig1::Fig1Protocol {
        points: 1,
        ..Default::default()
    };
    assert!(matches!(
        fig1::isovelocity_shortening(p, &bad),
        Err(metab_reproduce::ReproduceError::Protocol { .. })
    ));
    let bad = fig2::Fig2Protocol {
        stretch_lceopt: -0.1,
        ..Default::default()
    };
    assert!(fig2::isovelocity_lengthening(p, &bad).is_err());
    let bad = fig3::Fig3Protocol {
        amplitude_frac_l0: 0.0,
        ..Default::default()
    };
    assert!(fig3::cyclic_contractions(p, &bad, 2.0, "soleus", false).is_err());
    let bad = fig4::Fig4Protocol {
        muscle: "biceps".into(),
        ..Default::default()
    };
    assert!(matches!(
        fig4::run(&s, &bad),
        Err(metab_reproduce::ReproduceError::MissingMuscle(_))
    ));
    let bad = fig4::Fig4Protocol {
        levels: vec![0.5, 1.5],
        ..Default::default()
    };
    assert!(fig4::run(&s, &bad).is_err());
}

/// The grid + Nelder–Mead optimum is not beaten by a denser grid of timings.
#[test]
fn fig3_timing_optimum_beats_a_dense_grid() {
    let s = set();
    let p = s.get("soleus").unwrap();
    let proto = fig3::Fig3Protocol::default();
    let r = fig3::cyclic_contractions(p, &proto, 2.0, "soleus", false).unwrap();
    let mut best = f64::NEG_INFINITY;
    for i in 0..20 {
        for j in 1..10 {
            let w = fig3::mean_power(p, &proto, 2.0, i as f64 / 20.0, j as f64 / 10.0).unwrap();
            best = best.max(w);
        }
    }
    assert!(
        r.mean_power_w_per_kg >= best - 1e-9,
        "optimum {} < grid {best}",
        r.mean_power_w_per_kg
    );
    let again = fig3::mean_power(p, &proto, 2.0, r.onset_phase, r.duty).unwrap();
    assert_eq!(
        again, r.mean_power_w_per_kg,
        "reported power is that of the reported timing"
    );
}
