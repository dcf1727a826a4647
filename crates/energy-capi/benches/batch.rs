//! Benchmark: batch evaluation through the C ABI (target ≤ 30 ns per muscle).
//!
//! `cargo bench -p metab-energy-capi`. One run measures (best of many rounds each; the
//! two Rust-side measurements alternate round by round):
//! - from C: `benches/batch.c`, compiled here with `cc` against the release
//!   `libmetab_energy_capi.so` and the checked-in header, calling `metab_model_rates` for
//!   16 muscles per step along a 200-step trajectory swept 10 times (the way a
//!   simulation calls it, its states in cache),
//!   and `metab_energy_rates` (one muscle from plain numbers, options and model compiled
//!   and every value checked on each call);
//! - from Rust through the same `extern "C"` functions (no dynamic linking), for
//!   comparison;
//! - the energy crate's own `MuscleEnergy::rates` on the same states (no checks), so the
//!   cost of the ABI's input checks shows as a ratio.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use metab_energy::{EnergyOptions, EnergyParams, MuscleEnergy, MuscleMass, MuscleState};
use metab_energy_capi::{
    metab_model_free, metab_model_new, metab_model_rates, MetabMuscle, MetabMuscleState,
    MetabRates, METAB_OK,
};

const MUSCLES: usize = 16;
/// Steps of the trajectory (200 × 16 states, 180 kB: cache-resident, as a simulation's
/// states of the current step are), swept `PASSES` times per round.
const STEPS: usize = 200;
const PASSES: usize = 10;

fn trajectory() -> Vec<MetabMuscleState> {
    let mut out = Vec::with_capacity(STEPS * MUSCLES);
    for k in 0..STEPS {
        let t = k as f64 * 1e-3;
        for j in 0..MUSCLES {
            let phase = 2.0 * std::f64::consts::PI * (t + j as f64 / MUSCLES as f64);
            let stim = 0.5 + 0.5 * phase.sin();
            out.push(MetabMuscleState {
                stim,
                act: (0.5 + 0.5 * (phase - 0.3).sin()).max(0.01),
                lce_m: 0.08 * (1.0 + 0.3 * phase.cos()),
                lce_opt_m: 0.08,
                vce_m_per_s: -0.08 * 0.3 * 2.0 * std::f64::consts::PI * phase.sin(),
                fce_n: 1500.0 * stim,
                fiso: (1.0 - (0.3 * phase.cos() / 0.56).powi(2)).clamp(0.0, 1.0),
                fpe_n: 0.0,
            });
        }
    }
    out
}

fn muscles() -> Vec<MetabMuscle> {
    (0..MUSCLES)
        .map(|j| MetabMuscle {
            ft_percent: 20.0 + 3.0 * j as f64,
            mass_kg: 0.2 + 0.05 * j as f64,
            fmax_n: 0.0,
        })
        .collect()
}

/// ns per item of one round of `f` (which does `per_round` items).
fn round_ns(per_round: usize, f: &mut impl FnMut() -> f64) -> f64 {
    let t0 = Instant::now();
    black_box(f());
    t0.elapsed().as_secs_f64() * 1e9 / per_round as f64
}

/// The directory holding `libmetab_energy_capi.so` of this (release) build.
fn library_dir() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let deps = exe.parent()?.to_path_buf();
    let profile = deps.parent()?.to_path_buf();
    [deps, profile]
        .into_iter()
        .find(|d| d.join("libmetab_energy_capi.so").exists())
}

fn c_bench() -> Result<String, String> {
    let lib = library_dir().ok_or("libmetab_energy_capi.so not found next to the bench")?;
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let exe = std::env::temp_dir().join(format!("metab-capi-bench-{}", std::process::id()));
    let status = Command::new("cc")
        .args(["-O2", "-std=c99", "-Wall", "-Werror"])
        .arg(manifest.join("benches/batch.c"))
        .arg("-I")
        .arg(manifest.join("include"))
        .arg("-L")
        .arg(&lib)
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .args(["-lmetab_energy_capi", "-lm", "-o"])
        .arg(&exe)
        .status()
        .map_err(|e| format!("cannot run cc: {e}"))?;
    if !status.success() {
        return Err("cc failed on benches/batch.c".into());
    }
    let out = Command::new(&exe)
        .output()
        .map_err(|e| format!("cannot run the C bench: {e}"))?;
    let _ = std::fs::remove_file(&exe);
    if !out.status.success() {
        return Err(format!(
            "C bench failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

fn main() {
    let states = trajectory();
    let table = muscles();

    // SAFETY: `table` holds MUSCLES valid muscles; NULL options are the defaults.
    let model = unsafe { metab_model_new(std::ptr::null(), table.as_ptr(), MUSCLES) };
    assert!(!model.is_null());
    let mut out = vec![MetabRates::default(); MUSCLES];
    let mut through_abi_round = || {
        let mut s = 0.0;
        for step in states.chunks_exact(MUSCLES).cycle().take(PASSES * STEPS) {
            // SAFETY: model is live; step and out hold MUSCLES elements each.
            let status =
                unsafe { metab_model_rates(model, step.as_ptr(), MUSCLES, out.as_mut_ptr()) };
            debug_assert_eq!(status, METAB_OK);
            s += out[0].total;
        }
        s
    };

    let opts = EnergyOptions::default();
    let native: Vec<MuscleEnergy> = table
        .iter()
        .map(|m| {
            let p = EnergyParams::new(m.ft_percent, MuscleMass::Kg(m.mass_kg)).unwrap();
            MuscleEnergy::new(&p, &opts).unwrap()
        })
        .collect();
    let native_states: Vec<MuscleState> = states
        .iter()
        .map(|s| MuscleState {
            stim: s.stim,
            act: s.act,
            lce: s.lce_m,
            lce_opt: s.lce_opt_m,
            vce: s.vce_m_per_s,
            fce: s.fce_n,
            fiso: s.fiso,
            fpe: s.fpe_n,
        })
        .collect();
    let mut direct_round = || {
        let mut s = 0.0;
        for step in native_states
            .chunks_exact(MUSCLES)
            .cycle()
            .take(PASSES * STEPS)
        {
            for (m, st) in native.iter().zip(step) {
                s += black_box(m).rates(black_box(st)).total;
            }
        }
        s
    };
    // Rounds alternate so that load from other processes hits both alike.
    let (mut through_abi, mut direct) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..41 {
        through_abi = through_abi.min(round_ns(PASSES * STEPS * MUSCLES, &mut through_abi_round));
        direct = direct.min(round_ns(PASSES * STEPS * MUSCLES, &mut direct_round));
    }
    // SAFETY: model came from metab_model_new and is not used after this.
    unsafe { metab_model_free(model) };

    match c_bench() {
        Ok(text) => print!("{text}"),
        Err(e) => println!("C ABI batch from C: not measured ({e})"),
    }
    println!(
        "C ABI batch from Rust (metab_model_rates, {MUSCLES} muscles/call, UMB03): {through_abi:.2} ns/muscle (target <= 30 ns)"
    );
    println!(
        "energy crate MuscleEnergy::rates, same states, no input checks:   {direct:.2} ns/muscle (ABI/native {:.2})",
        through_abi / direct
    );
}
