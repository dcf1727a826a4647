//! The C ABI from a C program: `tests/c/smoke.c` compiled here with `cc` against the
//! checked-in header and the built `libmetab_energy_capi.so`, run, and its output checked
//! against the energy crate and against Rust's view of the struct layouts.

mod common;

use std::collections::HashMap;
use std::mem::{offset_of, size_of};
use std::process::Command;
use std::sync::OnceLock;

use common::{
    bhargava_fd, expected, library_dir, manifest_dir, scratch, state, terms, umb10_smooth,
};
use metab_energy::EnergyOptions;
use metab_energy_capi::{MetabMuscle, MetabMuscleState, MetabOptions, MetabRates};

/// The smoke program's output, compiled and run once for all tests of this file.
fn run_smoke() -> &'static HashMap<String, String> {
    static OUT: OnceLock<HashMap<String, String>> = OnceLock::new();
    OUT.get_or_init(compile_and_run)
}

fn compile_and_run() -> HashMap<String, String> {
    let lib = library_dir();
    let exe = scratch("smoke");
    let cc = Command::new("cc")
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"])
        .arg(manifest_dir().join("tests/c/smoke.c"))
        .arg("-I")
        .arg(manifest_dir().join("include"))
        .arg("-L")
        .arg(&lib)
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .args(["-lmetab_energy_capi", "-lm", "-o"])
        .arg(&exe)
        .output()
        .expect("cc runs (gcc is part of the test environment)");
    assert!(
        cc.status.success(),
        "cc failed:\n{}",
        String::from_utf8_lossy(&cc.stderr)
    );
    let out = Command::new(&exe).output().expect("smoke runs");
    let _ = std::fs::remove_file(&exe);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "smoke.c failed:\n{}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
        .lines()
        .filter_map(|l| {
            let (k, v) = l.split_once(' ')?;
            // "size X n" and "offset X.f n" keep their second word in the key.
            if k == "size" || k == "offset" {
                let (name, n) = v.split_once(' ')?;
                Some((format!("{k} {name}"), n.to_owned()))
            } else {
                Some((k.to_owned(), v.to_owned()))
            }
        })
        .collect()
}

fn numbers(s: &str) -> Vec<f64> {
    s.split_whitespace().map(|x| x.parse().unwrap()).collect()
}

#[test]
fn c_program_sees_the_layouts_rust_has() {
    let out = run_smoke();
    let size = |name: &str| out[&format!("size {name}")].parse::<usize>().unwrap();
    assert_eq!(size("MetabOptions"), size_of::<MetabOptions>());
    assert_eq!(size("MetabMuscle"), size_of::<MetabMuscle>());
    assert_eq!(size("MetabMuscleState"), size_of::<MetabMuscleState>());
    assert_eq!(size("MetabRates"), size_of::<MetabRates>());
    let off = |name: &str| out[&format!("offset {name}")].parse::<usize>().unwrap();
    macro_rules! same {
        ($t:ident, $($f:ident),+) => {
            $(assert_eq!(off(concat!(stringify!($t), ".", stringify!($f))), offset_of!($t, $f),
                concat!(stringify!($t), ".", stringify!($f)));)+
        };
    }
    same!(
        MetabOptions,
        model,
        heat_floor,
        slow_twitch_cap,
        aerobic_factor,
        heat_floor_w_per_kg,
        vmax_ft,
        ft_st_vmax_ratio,
        smooth_b,
        smooth_epsilon
    );
    same!(MetabMuscle, ft_percent, mass_kg, fmax_n);
    same!(
        MetabMuscleState,
        stim,
        act,
        lce_m,
        lce_opt_m,
        vce_m_per_s,
        fce_n,
        fiso,
        fpe_n
    );
    same!(
        MetabRates,
        activation_heat,
        maintenance_heat,
        sl_heat,
        work_rate,
        total
    );
    assert_eq!(out["version"], env!("CARGO_PKG_VERSION"));
}

#[test]
fn c_program_gets_the_energy_crates_numbers() {
    let out = run_smoke();
    let soleus = state([1.0, 1.0, 0.055, 0.055, -0.66, 0.0, 1.0]);
    let single = expected(&EnergyOptions::anaerobic(), 20.0, 0.2, None, &soleus);
    assert_eq!(numbers(&out["single_umb03"]), terms(&single));
    let default = expected(&EnergyOptions::default(), 20.0, 0.2, None, &soleus);
    assert_eq!(numbers(&out["single_default"]), terms(&default));

    let muscles = [(20.0, 0.3), (50.0, 0.5), (65.0, 0.2)];
    let states = [
        [0.9, 0.6, 0.085, 0.08, -0.3, 800.0, 0.97],
        [0.2, 0.5, 0.07, 0.08, 0.25, 1200.0, 1.0],
        [0.0, 0.01, 0.08, 0.08, 0.0, 0.0, 1.0],
    ];
    for (i, ((ft, m), s)) in muscles.iter().zip(states).enumerate() {
        let r = expected(&umb10_smooth(), *ft, *m, None, &state(s));
        assert_eq!(
            numbers(&out[&format!("batch_umb10_smooth_{i}")]),
            terms(&r),
            "muscle {i}"
        );
    }
    let fd = expected(
        &bhargava_fd(),
        35.0,
        0.5,
        Some(2000.0),
        &state([0.9, 0.6, 0.088, 0.08, -0.3, 700.0, 0.8]),
    );
    assert_eq!(numbers(&out["single_bhargava04_fd"]), terms(&fd));
    // With the passive fibre force: the energy crate's, α of FCE + FPE.
    let passive = metab_energy::MuscleState {
        fpe: 250.0,
        ..state([0.9, 0.6, 0.088, 0.08, -0.3, 700.0, 0.8])
    };
    let fdp = expected(&bhargava_fd(), 35.0, 0.5, Some(2000.0), &passive);
    assert_eq!(numbers(&out["batch_bhargava04_fd_passive"]), terms(&fdp));
    let alpha = 0.16 * 0.8 * 2000.0 * 0.6 + 0.18 * (700.0 + 250.0);
    assert!((fdp.sl_heat - alpha * 0.3 / 0.5).abs() < 1e-9, "{fdp:?}");
}

#[test]
fn c_program_gets_errors_naming_muscle_and_field() {
    let out = run_smoke();
    assert_eq!(out["failures"], "0");
    assert!(out["error_nan"].contains("muscle 1") && out["error_nan"].contains("stim"));
    assert!(out["error_length"].contains("2 states") && out["error_length"].contains("3 muscles"));
    assert!(out["error_model"].contains("model") && out["error_model"].contains('9'));
    assert!(out["error_fmax"].contains("muscle 0") && out["error_fmax"].contains("fmax_n"));
    assert!(out["error_ft"].contains("ft_percent") && out["error_ft"].contains("120"));
    assert!(out["error_fpe"].contains("muscle 1") && out["error_fpe"].contains("fpe_n"));
}
