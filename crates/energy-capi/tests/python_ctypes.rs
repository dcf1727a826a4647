//! The C ABI from Python through ctypes: `tests/python/smoke.py` run with `python3` on the
//! built `libmetab_energy_capi.so`; its results checked against the energy crate.

mod common;

use std::process::Command;

use common::{expected, library_dir, manifest_dir, state, terms};
use metab_energy::{EnergyModel, EnergyOptions};

#[test]
fn python_ctypes_gets_the_energy_crates_numbers_and_errors() {
    let so = library_dir().join("libmetab_energy_capi.so");
    let out = Command::new("python3")
        .arg(manifest_dir().join("tests/python/smoke.py"))
        .arg(&so)
        .output()
        .expect("python3 runs (it is part of the test environment)");
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "smoke.py failed:\n{}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(v["failures"], serde_json::json!([]));
    assert_eq!(v["version"], env!("CARGO_PKG_VERSION"));

    let nums = |x: &serde_json::Value| -> Vec<f64> {
        x.as_array()
            .unwrap()
            .iter()
            .map(|y| y.as_f64().unwrap())
            .collect()
    };
    let soleus = state([1.0, 1.0, 0.055, 0.055, -0.66, 0.0, 1.0]);
    let single = expected(&EnergyOptions::anaerobic(), 20.0, 0.2, None, &soleus);
    assert_eq!(nums(&v["single_umb03"]), terms(&single));

    // Python's json writes the shortest round-trip repr of each double, so the numbers
    // come back bit for bit.
    let uchida = EnergyOptions::default().with_model(EnergyModel::Uchida16);
    let steps = v["uchida16_steps"].as_array().unwrap();
    assert_eq!(steps.len(), 5);
    for step in steps {
        for (i, (s, r)) in step["states"]
            .as_array()
            .unwrap()
            .iter()
            .zip(step["rates"].as_array().unwrap())
            .enumerate()
        {
            let s: [f64; 7] = nums(s).try_into().unwrap();
            let want = expected(
                &uchida,
                20.0 + 15.0 * i as f64,
                0.2 + 0.1 * i as f64,
                None,
                &state(s),
            );
            assert_eq!(nums(r), terms(&want), "muscle {i}");
        }
    }
    let passive = metab_energy::MuscleState {
        fpe: 250.0,
        ..state([0.9, 0.6, 0.104, 0.08, -0.3, 700.0, 0.8])
    };
    let bhargava = EnergyOptions::default().with_model(EnergyModel::BHARGAVA04);
    let want = expected(&bhargava, 35.0, 0.5, None, &passive);
    assert_eq!(nums(&v["bhargava04_passive"]), terms(&want));
    let err = v["error_nan"].as_str().unwrap();
    assert!(err.contains("muscle 2") && err.contains("fce_n"), "{err}");
}
