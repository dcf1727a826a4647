//! The Python extension module `metab_mujoco._native` (feature `python`): the energy
//! models on arrays of muscle states, one call for a whole trajectory.

use metab_energy::{EnergyParams, MuscleEnergy, MuscleMass, MuscleState};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::config::Config;

/// Energy rates (W/kg) of one muscle over `n` states: returns the five lists
/// (activation, maintenance, shortening/lengthening heat, CE work, total).
///
/// `model` and `aerobic_factor` as the plugin's attributes; `fmax_n` is needed by
/// `bhargava04-force-dependent` only (0 = not given). `fpe` is the passive fibre force of
/// each state, N (`None`: 0 in every state); only BHARGAVA04 reads it, its α then taking
/// `fce + fpe` as OpenSim's Bhargava2004 probes do.
#[pyfunction]
#[pyo3(signature = (ft_percent, mass_kg, stim, act, lce, lce_opt, vce, fce, fiso, model = "umb03", aerobic_factor = 1.5, fmax_n = 0.0, fpe = None))]
#[allow(clippy::too_many_arguments)]
fn rates(
    ft_percent: f64,
    mass_kg: f64,
    stim: Vec<f64>,
    act: Vec<f64>,
    lce: Vec<f64>,
    lce_opt: Vec<f64>,
    vce: Vec<f64>,
    fce: Vec<f64>,
    fiso: Vec<f64>,
    model: &str,
    aerobic_factor: f64,
    fmax_n: f64,
    fpe: Option<Vec<f64>>,
) -> PyResult<[Vec<f64>; 5]> {
    let bad = |e: String| PyValueError::new_err(e);
    let s = aerobic_factor.to_string();
    let config = Config::parse(|k| match k {
        "model" => Some(model.to_string()),
        "aerobic_factor" => Some(s.clone()),
        _ => None,
    })
    .map_err(|e| bad(e.to_string()))?;
    let mut params =
        EnergyParams::new(ft_percent, MuscleMass::Kg(mass_kg)).map_err(|e| bad(e.to_string()))?;
    if fmax_n > 0.0 {
        params = params.with_fmax_n(fmax_n).map_err(|e| bad(e.to_string()))?;
    }
    let energy = MuscleEnergy::new(&params, &config.energy).map_err(|e| bad(e.to_string()))?;
    let n = stim.len();
    for (name, v) in [
        ("act", &act),
        ("lce", &lce),
        ("lce_opt", &lce_opt),
        ("vce", &vce),
        ("fce", &fce),
        ("fiso", &fiso),
    ] {
        if v.len() != n {
            return Err(bad(format!("`{name}` has {} values, `stim` {n}", v.len())));
        }
    }
    if let Some(v) = &fpe {
        if v.len() != n {
            return Err(bad(format!("`fpe` has {} values, `stim` {n}", v.len())));
        }
    }
    let mut out: [Vec<f64>; 5] = std::array::from_fn(|_| Vec::with_capacity(n));
    for i in 0..n {
        let state = MuscleState {
            stim: stim[i],
            act: act[i],
            lce: lce[i],
            lce_opt: lce_opt[i],
            vce: vce[i],
            fce: fce[i],
            fiso: fiso[i],
            fpe: fpe.as_ref().map_or(0.0, |f| f[i]),
        };
        state
            .validate()
            .map_err(|e| bad(format!("state {i}: {e}")))?;
        let r = energy.rates(&state);
        for (o, v) in out.iter_mut().zip([
            r.activation_heat,
            r.maintenance_heat,
            r.sl_heat,
            r.work_rate,
            r.total,
        ]) {
            o.push(v);
        }
    }
    Ok(out)
}

/// Whether the `metab.energy` plugin is registered with MuJoCo (it registers itself when
/// this library is loaded).
#[pyfunction]
fn is_registered() -> bool {
    crate::is_registered()
}

/// Why the plugin is not registered in this process (this library was not built for
/// its MuJoCo, or no MuJoCo was loaded first), or `None` when it is usable.
#[pyfunction]
fn load_error() -> Option<String> {
    crate::mujoco_release().err().map(|e| e.to_string())
}

/// The MuJoCo release the plugin is registered with (`"4.2.0"`), or `None`.
#[pyfunction]
fn mujoco_release() -> Option<String> {
    crate::mujoco_release().ok()
}

/// The MuJoCo releases this library has a binding for (`"3.17.0 and 4.2.0"`).
#[pyfunction]
fn built_for() -> String {
    crate::sys::built_for()
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rates, m)?)?;
    m.add_function(wrap_pyfunction!(is_registered, m)?)?;
    m.add_function(wrap_pyfunction!(load_error, m)?)?;
    m.add_function(wrap_pyfunction!(mujoco_release, m)?)?;
    m.add_function(wrap_pyfunction!(built_for, m)?)?;
    m.add(
        "PLUGIN_NAME",
        crate::PLUGIN_NAME.to_string_lossy().into_owned(),
    )?;
    Ok(())
}
