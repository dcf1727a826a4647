//! Shared by the integration tests: where the built library is, and the expected numbers
//! straight from the energy crate.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use metab_energy::{
    Bhargava04Shortening, EnergyModel, EnergyOptions, EnergyParams, EnergyRates, MuscleEnergy,
    MuscleMass, MuscleState, Smoothing,
};

/// The directory holding `libmetab_energy_capi.so` of this build (cargo builds the cdylib
/// with the rlib the tests link).
pub fn library_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let deps = exe.parent().expect("deps directory");
    for dir in [deps, deps.parent().expect("profile directory")] {
        if dir.join("libmetab_energy_capi.so").exists() {
            return dir.to_path_buf();
        }
    }
    panic!(
        "libmetab_energy_capi.so not found in {} or its parent",
        deps.display()
    );
}

/// The crate's directory.
pub fn manifest_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A unique scratch path under the system temporary directory.
pub fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("metab-capi-{}-{name}", std::process::id()))
}

/// The energy crate's own result for a muscle and state.
pub fn expected(
    opts: &EnergyOptions,
    ft: f64,
    mass: f64,
    fmax: Option<f64>,
    st: &MuscleState,
) -> EnergyRates {
    let mut p = EnergyParams::new(ft, MuscleMass::Kg(mass)).unwrap();
    if let Some(f) = fmax {
        p = p.with_fmax_n(f).unwrap();
    }
    MuscleEnergy::new(&p, opts).unwrap().rates(st)
}

/// `[activation, maintenance, sl, work, total]`.
pub fn terms(r: &EnergyRates) -> [f64; 5] {
    [
        r.activation_heat,
        r.maintenance_heat,
        r.sl_heat,
        r.work_rate,
        r.total,
    ]
}

/// State from `[stim, act, lce, lce_opt, vce, fce, fiso]`, no passive force (FPE = 0).
pub fn state(v: [f64; 7]) -> MuscleState {
    MuscleState {
        stim: v[0],
        act: v[1],
        lce: v[2],
        lce_opt: v[3],
        vce: v[4],
        fce: v[5],
        fiso: v[6],
        fpe: 0.0,
    }
}

/// UMB10 with smooth form b = 100 (as the C and Python smoke tests use).
pub fn umb10_smooth() -> EnergyOptions {
    EnergyOptions {
        model: EnergyModel::Umb10,
        smoothing: Some(Smoothing::new(100.0)),
        ..Default::default()
    }
}

/// BHARGAVA04 with force-dependent shortening heat.
pub fn bhargava_fd() -> EnergyOptions {
    EnergyOptions::default().with_model(EnergyModel::Bhargava04 {
        shortening: Bhargava04Shortening::ForceDependent,
    })
}
