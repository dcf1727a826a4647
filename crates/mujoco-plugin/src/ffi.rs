//! What the plugin's callbacks share across MuJoCo releases, and the registration:
//! when the library is loaded it checks the process's MuJoCo ([`crate::sys::mujoco`])
//! and registers the callbacks of that release's glue (`glue.rs`, compiled once per
//! binding), or, for a release it was not built for, registers nothing and says so in
//! one line on stderr (a model using `metab.energy` then fails to load). Every
//! `extern "C"` function catches panics (none crosses into MuJoCo) and reports failures
//! by its return value with a message on stderr; none calls `mju_error`.

use std::ffi::{c_int, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::instance::{Instance, Lanes, MuscleStates, LANES};
use crate::position::{FastModel, StepData};
use crate::sys::{self, LoadError, Release};

/// The plugin's name in MJCF (`<plugin plugin="metab.energy">`): computed at the
/// acceleration stage, from `actuator_force`.
pub const PLUGIN_NAME: &CStr = c"metab.energy";

/// The position-stage variant's name ([`crate::position`]): the same sensor, computed
/// before the velocity stage from MuJoCo's muscle functions, without the
/// `mj_rnePostConstraint` an acceleration-stage sensor costs.
pub const FAST_PLUGIN_NAME: &CStr = c"metab.energy.fast";

/// What `mjData.plugin_data[instance]` points to (an `Arc`, so that copies of an
/// `mjData` share it; it is never mutated after `init`).
pub(crate) struct Attached {
    pub(crate) instance: Instance,
    pub(crate) sensor_adr: usize,
    pub(crate) state_adr: usize,
    /// For `metab.energy.fast`: the measured muscles' force models, in
    /// [`Instance::measured_ids`] order.
    pub(crate) position: Option<FastModel>,
}

pub(crate) fn say(instance: c_int, message: &str) {
    eprintln!(
        "{}: plugin instance {instance}: {message}",
        PLUGIN_NAME.to_string_lossy()
    );
}

/// Runs `f`, turning a panic into `fallback` with a message (no unwinding into C).
pub(crate) fn guard<T>(instance: c_int, what: &str, fallback: T, f: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(v) => v,
        Err(_) => {
            say(instance, &format!("internal error (panic) in {what}"));
            fallback
        }
    }
}

pub(crate) fn to_usize(n: i64) -> usize {
    usize::try_from(n).unwrap_or(0)
}

/// The sensor size returned for a bad configuration (MuJoCo accepts it and goes on to
/// `init`, which reports the error and fails the load).
pub(crate) const BAD_CONFIG_DIM: c_int = 0;

/// Whether model `m` is new to `seen` (then it is recorded): the once-per-model test of
/// the warnings below. A poisoned lock counts as seen (no warning rather than a panic).
fn first_time_for(seen: &std::sync::Mutex<Vec<usize>>, m: usize) -> bool {
    let Ok(mut seen) = seen.lock() else {
        return false;
    };
    if seen.contains(&m) {
        return false;
    }
    seen.push(m);
    true
}

/// Models already warned about their actuators that are not measured (by address; one
/// warning per model, not per mjData).
static WARNED: std::sync::Mutex<Vec<usize>> = std::sync::Mutex::new(Vec::new());

/// The warning about actuators not measured, once per model (`m`: its address).
pub(crate) fn warn_ignored_once(m: usize, instance: c_int, inst: &Instance) {
    if inst.ignored.is_empty() {
        return;
    }
    if !first_time_for(&WARNED, m) {
        return;
    }
    say(
        instance,
        &format!(
            "warning: {} actuator(s) without muscle dynamics, gain and bias are not \
             measured (their power is 0): {}",
            inst.ignored.len(),
            inst.ignored.join(", ")
        ),
    );
}

/// The position-stage variant's muscle states, for [`Instance::compute_states`].
pub(crate) struct FastStates<'a> {
    /// In [`Instance::measured_ids`] order.
    pub(crate) forces: &'a FastModel,
    pub(crate) step: &'a StepData,
}

impl MuscleStates for FastStates<'_> {
    #[inline(always)]
    fn states(&mut self, first: usize, n: usize, x: &mut Lanes, bad: &mut [bool; LANES]) {
        // SAFETY: `compute_states` passes groups of the measured muscles, which `forces`
        // has; `step` was read from the mjData being computed.
        unsafe { self.forces.states(first, n, self.step, x, bad) }
    }
}

/// Models already warned that `metab.energy.fast` gives NaN with sleeping enabled.
static WARNED_SLEEP: std::sync::Mutex<Vec<usize>> = std::sync::Mutex::new(Vec::new());

/// The warning that sleeping gives NaN, once per model (`m`: its address).
pub(crate) fn warn_sleep_once(m: usize, instance: c_int) {
    if !first_time_for(&WARNED_SLEEP, m) {
        return;
    }
    say(
        instance,
        &format!(
            "{}: sleeping is enabled (a sleeping actuator's force is 0, which it does not \
             reproduce): its values are NaN; use plugin=\"{}\"",
            FAST_PLUGIN_NAME.to_string_lossy(),
            PLUGIN_NAME.to_string_lossy()
        ),
    );
}

/// Whether a plugin named `metab.energy` is registered with the process's MuJoCo
/// (false when this library does not fit it).
pub fn is_registered() -> bool {
    match sys::mujoco() {
        Ok(m) => match m.release {
            #[cfg(feature = "mujoco-3-17")]
            Release::V3_17 => sys::v3_17::glue::registered(PLUGIN_NAME),
            #[cfg(feature = "mujoco-4-2")]
            Release::V4_2 => sys::v4_2::glue::registered(PLUGIN_NAME),
        },
        Err(_) => false,
    }
}

/// Registers `metab.energy` and `metab.energy.fast` with the process's MuJoCo, each
/// unless a plugin of its name is already registered (this library loaded twice, from
/// the same or another path). Returns the slot of `metab.energy`, or `None` when it was
/// already there.
///
/// # Errors
/// [`LoadError`] when no libmujoco is loaded or its release is not one this library
/// was built for ([`sys::built_for`]): then nothing is registered.
pub fn register() -> Result<Option<c_int>, LoadError> {
    let m = sys::mujoco().as_ref().map_err(Clone::clone)?;
    Ok(match m.release {
        #[cfg(feature = "mujoco-3-17")]
        Release::V3_17 => sys::v3_17::glue::register(),
        #[cfg(feature = "mujoco-4-2")]
        Release::V4_2 => sys::v4_2::glue::register(),
    })
}

/// The MuJoCo release the plugin is registered with (`3.17.0`), or why it is not.
///
/// # Errors
/// As [`register`].
pub fn mujoco_release() -> Result<String, LoadError> {
    sys::mujoco()
        .as_ref()
        .map(|m| m.release.name())
        .map_err(Clone::clone)
}

extern "C" fn register_on_load() {
    match catch_unwind(register) {
        Ok(Ok(_)) => {}
        Ok(Err(e)) => eprintln!("{}: {e}", PLUGIN_NAME.to_string_lossy()),
        Err(_) => eprintln!(
            "{}: internal error (panic) while registering",
            PLUGIN_NAME.to_string_lossy()
        ),
    }
}

/// Runs [`register`] when the library is loaded (`mj_loadPluginLibrary`, `dlopen`).
#[used]
#[link_section = ".init_array"]
static REGISTER_ON_LOAD: extern "C" fn() = register_on_load;
