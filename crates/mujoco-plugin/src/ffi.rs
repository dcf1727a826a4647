//! The binding: the `mjpPlugin` callbacks MuJoCo calls, and the registration. Every
//! `extern "C"` function catches panics (none crosses into MuJoCo) and reports failures
//! by its return value with a message on stderr; none calls `mju_error`.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;

use metab_mujoco_map::{ActuatorParams, GAIN_PARAMS};
use mujoco_rs::mujoco_c as mj;

use crate::config::{Config, ConfigError, ATTRIBUTES};
use crate::instance::{ActuatorView, Instance, Lanes, MuscleStates, LANES};
use crate::position::{actuation_disabled, sleep_enabled, FastModel, StepData};

/// The plugin's name in MJCF (`<plugin plugin="metab.energy">`): computed at the
/// acceleration stage, from `actuator_force`.
pub const PLUGIN_NAME: &CStr = c"metab.energy";

/// The position-stage variant's name ([`crate::position`]): the same sensor, computed
/// before the velocity stage from MuJoCo's muscle functions, without the
/// `mj_rnePostConstraint` an acceleration-stage sensor costs.
pub const FAST_PLUGIN_NAME: &CStr = c"metab.energy.fast";

/// What `mjData.plugin_data[instance]` points to (an `Arc`, so that copies of an
/// `mjData` share it; it is never mutated after `init`).
struct Attached {
    instance: Instance,
    sensor_adr: usize,
    state_adr: usize,
    /// For `metab.energy.fast`: the measured muscles' force models, in
    /// [`Instance::measured_ids`] order.
    position: Option<FastModel>,
}

fn say(instance: c_int, message: &str) {
    eprintln!(
        "{}: plugin instance {instance}: {message}",
        PLUGIN_NAME.to_string_lossy()
    );
}

/// Runs `f`, turning a panic into `fallback` with a message (no unwinding into C).
fn guard<T>(instance: c_int, what: &str, fallback: T, f: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(v) => v,
        Err(_) => {
            say(instance, &format!("internal error (panic) in {what}"));
            fallback
        }
    }
}

fn to_usize(n: i64) -> usize {
    usize::try_from(n).unwrap_or(0)
}

/// Reads the instance's config attributes.
///
/// # Safety
/// `m` must be a valid `mjModel` and `instance` one of its plugin instances.
unsafe fn config(m: *const mj::mjModel, instance: c_int) -> Result<Config, ConfigError> {
    let get = |key: &str| -> Option<String> {
        let key = std::ffi::CString::new(key).ok()?;
        // SAFETY: `m` is valid, `instance` is its plugin id and `key` a NUL-terminated
        // string; MuJoCo returns NULL or a string owned by the model.
        let value = unsafe { mj::mj_getPluginConfig(m, instance, key.as_ptr()) };
        if value.is_null() {
            None
        } else {
            // SAFETY: non-NULL values are NUL-terminated strings in `m->plugin_attr`.
            Some(
                unsafe { CStr::from_ptr(value) }
                    .to_string_lossy()
                    .into_owned(),
            )
        }
    };
    Config::parse(get)
}

/// The actuators' names (set before the compiler asks for the sensor's size).
///
/// # Safety
/// `m` must be a valid `mjModel`.
unsafe fn names(m: *const mj::mjModel) -> Vec<String> {
    // SAFETY: the caller passes MuJoCo's model pointer, valid for the call.
    let model = unsafe { &*m };
    (0..to_usize(model.nactuator))
        .map(|i| {
            // SAFETY: `names` holds a NUL-terminated name at each of the `nactuator`
            // `name_actuatoradr` entries.
            let name = unsafe {
                let adr = *model.name_actuatoradr.add(i);
                CStr::from_ptr(model.names.add(usize::try_from(adr).unwrap_or(0)))
                    .to_string_lossy()
                    .into_owned()
            };
            if name.is_empty() {
                format!("#{i}")
            } else {
                name
            }
        })
        .collect()
}

/// Reads the instance's config attributes and the model's actuators, and compiles it.
///
/// # Safety
/// `m` must be a valid compiled `mjModel` and `instance` one of its plugin instances.
unsafe fn compile(m: *const mj::mjModel, instance: c_int) -> Result<Instance, ConfigError> {
    // SAFETY: as the caller promises.
    let (config, names) = unsafe { (config(m, instance)?, names(m)) };
    // SAFETY: the caller passes MuJoCo's model pointer, valid for the call.
    let model = unsafe { &*m };
    let mut actuators = Vec::with_capacity(names.len());
    for (i, name) in names.into_iter().enumerate() {
        // SAFETY: every per-actuator array of a compiled model has `nactuator` rows of
        // the widths read here (`mjNGAIN` = `mjNBIAS` = 10), the per-output arrays
        // (lengthrange, 2 wide, and acc0) `nout` rows, and `outadr < nout`.
        let view = unsafe {
            let row =
                |p: *const f64, i: usize, w: usize| std::slice::from_raw_parts(p.add(i * w), w);
            let mut gainprm = [0.0; GAIN_PARAMS];
            gainprm.copy_from_slice(row(model.actuator_gainprm, i, GAIN_PARAMS));
            let mut biasprm = [0.0; GAIN_PARAMS];
            biasprm.copy_from_slice(row(model.actuator_biasprm, i, GAIN_PARAMS));
            // A muscle has one control and one force output; MuJoCo's per-control and
            // per-output arrays are indexed by their addresses, not the actuator id
            // (they differ after an actuator with several, e.g. <pid input="pos vel">).
            let single = *model.actuator_ctrlnum.add(i) == 1 && *model.actuator_outnum.add(i) == 1;
            let ctrl_adr = usize::try_from(*model.actuator_ctrladr.add(i)).unwrap_or(0);
            let out_adr = usize::try_from(*model.actuator_outadr.add(i)).unwrap_or(0);
            let lr = row(model.actuator_lengthrange, out_adr, 2);
            let dyn_type = *model.actuator_dyntype.add(i);
            let gain_type = *model.actuator_gaintype.add(i);
            let bias_type = *model.actuator_biastype.add(i);
            let act_adr = *model.actuator_actadr.add(i);
            let act_num = *model.actuator_actnum.add(i);
            ActuatorView {
                name,
                muscle: single
                    && dyn_type == mj::mjtDyn::mjDYN_MUSCLE as c_int
                    && gain_type == mj::mjtGain::mjGAIN_MUSCLE as c_int,
                ctrl_adr,
                out_adr,
                muscle_bias: if bias_type == mj::mjtBias::mjBIAS_MUSCLE as c_int {
                    Some(true)
                } else if bias_type == mj::mjtBias::mjBIAS_NONE as c_int {
                    Some(false)
                } else {
                    None
                },
                act_adr: (act_adr >= 0 && act_num > 0)
                    .then(|| usize::try_from(act_adr + act_num - 1).unwrap_or(0)),
                params: ActuatorParams {
                    gainprm,
                    biasprm,
                    lengthrange: [lr[0], lr[1]],
                    acc0: *model.actuator_acc0.add(out_adr),
                },
            }
        };
        actuators.push(view);
    }
    Instance::new(&config, &actuators)
}

unsafe extern "C" fn nstate(_m: *const mj::mjModel, _instance: c_int) -> c_int {
    1
}

unsafe extern "C" fn nsensordata(
    m: *const mj::mjModel,
    instance: c_int,
    _sensor_id: c_int,
) -> c_int {
    guard(instance, "nsensordata", -1, || {
        // SAFETY: MuJoCo passes its model (names set, actuators not yet compiled) and
        // one of its instances.
        let checked = unsafe { config(m, instance) }
            .and_then(|c| Instance::precheck(&c, &unsafe { names(m) }));
        // A bad configuration is not reported here: MuJoCo asks for the size more than
        // once per load, and the `init` it then calls (the compiler makes an mjData)
        // fails on the same error and reports it, once.
        checked.map_or(BAD_CONFIG_DIM, |dim| c_int::try_from(dim).unwrap_or(-1))
    })
}

/// The sensor size returned for a bad configuration (MuJoCo accepts it and goes on to
/// `init`, which reports the error and fails the load).
const BAD_CONFIG_DIM: c_int = 0;

/// Whether model `m` is new to `seen` (then it is recorded): the once-per-model test of
/// the warnings below. A poisoned lock counts as seen (no warning rather than a panic).
fn first_time_for(seen: &std::sync::Mutex<Vec<usize>>, m: *const mj::mjModel) -> bool {
    let Ok(mut seen) = seen.lock() else {
        return false;
    };
    if seen.contains(&(m as usize)) {
        return false;
    }
    seen.push(m as usize);
    true
}

/// Models already warned about their actuators that are not measured (by address; one
/// warning per model, not per mjData).
static WARNED: std::sync::Mutex<Vec<usize>> = std::sync::Mutex::new(Vec::new());

fn warn_ignored_once(m: *const mj::mjModel, instance: c_int, inst: &Instance) {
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

unsafe extern "C" fn init(m: *const mj::mjModel, d: *mut mj::mjData, instance: c_int) -> c_int {
    // SAFETY: MuJoCo's arguments, passed on.
    unsafe { init_either(m, d, instance, false) }
}

unsafe extern "C" fn init_fast(
    m: *const mj::mjModel,
    d: *mut mj::mjData,
    instance: c_int,
) -> c_int {
    // SAFETY: MuJoCo's arguments, passed on.
    unsafe { init_either(m, d, instance, true) }
}

/// `init` of either variant (`fast`: `metab.energy.fast`).
///
/// # Safety
/// MuJoCo's `init` arguments.
unsafe fn init_either(
    m: *const mj::mjModel,
    d: *mut mj::mjData,
    instance: c_int,
    fast: bool,
) -> c_int {
    guard(instance, "init", -1, || {
        // SAFETY: MuJoCo passes its model and one of its instances.
        let inst = match unsafe { compile(m, instance) } {
            Ok(i) => i,
            Err(e) => {
                say(instance, &format!("bad configuration: {e}"));
                return -1;
            }
        };
        let position = if fast {
            // SAFETY: `m` is MuJoCo's compiled model, the ids are actuator ids (their
            // names in the same order).
            let models = unsafe { FastModel::new(m, &inst.measured_ids(), inst.names()) };
            match models {
                Ok(v) => Some(v),
                Err(r) => {
                    say(
                        instance,
                        &format!(
                            "{}: actuator `{}` {}: its force cannot be worked out before \
                             mj_fwdActuation; use plugin=\"{}\" for this model",
                            FAST_PLUGIN_NAME.to_string_lossy(),
                            r.actuator,
                            r.problem,
                            PLUGIN_NAME.to_string_lossy()
                        ),
                    );
                    return -1;
                }
            }
        } else {
            None
        };
        warn_ignored_once(m, instance, &inst);
        // SAFETY: `m` and `d` are MuJoCo's, valid for the call; the sensor and plugin
        // arrays have `nsensor` and `nplugin` entries; `instance < nplugin`.
        unsafe {
            let model = &*m;
            let k = usize::try_from(instance).unwrap_or(usize::MAX);
            let mut sensor = None;
            for s in 0..to_usize(model.nsensor) {
                if *model.sensor_type.add(s) == mj::mjtSensor::mjSENS_PLUGIN as c_int
                    && *model.sensor_plugin.add(s) == instance
                {
                    sensor = Some(s);
                    break;
                }
            }
            let Some(s) = sensor else {
                say(
                    instance,
                    "no <sensor><plugin instance=…/> uses this instance: add one",
                );
                return -1;
            };
            let dim = usize::try_from(*model.sensor_dim.add(s)).unwrap_or(0);
            if dim != inst.dim() {
                say(
                    instance,
                    &format!(
                        "sensor has {dim} values, the configuration gives {}",
                        inst.dim()
                    ),
                );
                return -1;
            }
            let attached = Arc::new(Attached {
                instance: inst,
                sensor_adr: usize::try_from(*model.sensor_adr.add(s)).unwrap_or(0),
                state_adr: usize::try_from(*model.plugin_stateadr.add(k)).unwrap_or(0),
                position,
            });
            *(*d).plugin_data.add(k) = Arc::into_raw(attached) as usize;
        }
        0
    })
}

/// The instance's attachment, if `init` set one.
///
/// # Safety
/// `d` must be a valid `mjData` whose `plugin_data` has an entry `instance`, set by
/// [`init`] or [`copy`] (or 0).
unsafe fn attached<'a>(d: *const mj::mjData, instance: c_int) -> Option<&'a Attached> {
    let k = usize::try_from(instance).ok()?;
    // SAFETY: as the caller promises; a non-zero entry is a live `Arc<Attached>`, kept
    // alive by this mjData until `destroy`.
    unsafe {
        let p = *(*d).plugin_data.add(k) as *const Attached;
        p.as_ref()
    }
}

unsafe extern "C" fn destroy(d: *mut mj::mjData, instance: c_int) {
    guard(instance, "destroy", (), || {
        let Ok(k) = usize::try_from(instance) else {
            return;
        };
        // SAFETY: `d` is MuJoCo's; a non-zero entry is the `Arc` that this mjData holds
        // (from `init` or `copy`), released once here and cleared.
        unsafe {
            let slot = (*d).plugin_data.add(k);
            let p = *slot as *const Attached;
            if !p.is_null() {
                drop(Arc::from_raw(p));
                *slot = 0;
            }
        }
    })
}

unsafe extern "C" fn copy(
    dest: *mut mj::mjData,
    _m: *const mj::mjModel,
    src: *const mj::mjData,
    instance: c_int,
) {
    guard(instance, "copy", (), || {
        let Ok(k) = usize::try_from(instance) else {
            return;
        };
        // SAFETY: both are MuJoCo's mjData of the same model. `src`'s entry is a live
        // Arc (or 0); `dest` gets its own strong count on it. If `dest` held another
        // Arc (MuJoCo did not overwrite it), that one is released.
        unsafe {
            let from = *(*src).plugin_data.add(k) as *const Attached;
            let slot = (*dest).plugin_data.add(k);
            let old = *slot as *const Attached;
            if !old.is_null() && old != from {
                drop(Arc::from_raw(old));
            }
            if !from.is_null() {
                Arc::increment_strong_count(from);
            }
            *slot = from as usize;
        }
    })
}

unsafe extern "C" fn reset(
    m: *const mj::mjModel,
    plugin_state: *mut f64,
    _plugin_data: *mut c_void,
    instance: c_int,
) {
    guard(instance, "reset", (), || {
        if plugin_state.is_null() || m.is_null() {
            return;
        }
        // SAFETY: MuJoCo passes this instance's slice of `plugin_state` (`nstate` = 1
        // value).
        unsafe { *plugin_state = 0.0 };
    })
}

unsafe extern "C" fn compute(
    m: *const mj::mjModel,
    d: *mut mj::mjData,
    instance: c_int,
    _capability_bit: c_int,
) {
    guard(instance, "compute", (), || {
        // SAFETY: MuJoCo's model and data; the attachment was set by `init`/`copy`.
        let Some(a) = (unsafe { attached(d, instance) }) else {
            return;
        };
        // SAFETY: `ctrl` has `nu` entries, `actuator_length/velocity/force` `nout`, `act`
        // `na`, `sensordata` `nsensordata` (the sensor's `dim` values start at
        // `sensor_adr`, checked in `init`), `plugin_state` `npluginstate`.
        unsafe {
            let model = &*m;
            let data = &mut *d;
            let nu = to_usize(model.nu);
            let nout = to_usize(model.nout);
            let na = to_usize(model.na);
            let sl = |p: *const f64, n: usize| std::slice::from_raw_parts(p, n);
            let out =
                std::slice::from_raw_parts_mut(data.sensordata.add(a.sensor_adr), a.instance.dim());
            let energy = *data.plugin_state.add(a.state_adr);
            match &a.position {
                None => {
                    a.instance.compute(
                        sl(data.ctrl, nu),
                        sl(data.act, na),
                        sl(data.actuator_length, nout),
                        sl(data.actuator_velocity, nout),
                        sl(data.actuator_force, nout),
                        energy,
                        out,
                    );
                }
                Some(_) if sleep_enabled(m) => {
                    warn_sleep_once(m, instance);
                    out.fill(f64::NAN);
                }
                Some(_) if actuation_disabled(model) => {
                    a.instance.compute_with(
                        sl(data.ctrl, nu),
                        sl(data.act, na),
                        sl(data.actuator_length, nout),
                        |_, _| (0.0, 0.0),
                        energy,
                        out,
                    );
                }
                Some(forces) => {
                    let step = StepData::new(m, d);
                    a.instance.compute_states(
                        FastStates {
                            forces,
                            step: &step,
                        },
                        energy,
                        out,
                    );
                }
            }
        }
    })
}

/// The position-stage variant's muscle states, for [`Instance::compute_states`].
struct FastStates<'a> {
    /// In [`Instance::measured_ids`] order.
    forces: &'a FastModel,
    step: &'a StepData,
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

fn warn_sleep_once(m: *const mj::mjModel, instance: c_int) {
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

unsafe extern "C" fn advance(m: *const mj::mjModel, d: *mut mj::mjData, instance: c_int) {
    guard(instance, "advance", (), || {
        // SAFETY: as in `compute`: the whole-body power is the sensor's first value,
        // written at this step's `mj_forward`.
        unsafe {
            let Some(a) = attached(d, instance) else {
                return;
            };
            let dt = (*m).opt.timestep;
            let data = &mut *d;
            let power = *data.sensordata.add(a.sensor_adr);
            *data.plugin_state.add(a.state_adr) += power * dt;
        }
    })
}

/// Whether a plugin named `metab.energy` is registered with MuJoCo.
pub fn is_registered() -> bool {
    registered(PLUGIN_NAME)
}

fn registered(name: &CStr) -> bool {
    // SAFETY: a NUL-terminated name; a NULL slot pointer is allowed.
    !unsafe { mj::mjp_getPlugin(name.as_ptr(), std::ptr::null_mut()) }.is_null()
}

/// Registers `metab.energy` and `metab.energy.fast` with MuJoCo, each unless a plugin of
/// its name is already registered (this library loaded twice, from the same or another
/// path). Returns the slot of `metab.energy`, or `None` when it was already there.
pub fn register() -> Option<c_int> {
    let slot = register_one(PLUGIN_NAME, false);
    register_one(FAST_PLUGIN_NAME, true);
    slot
}

fn register_one(name: &'static CStr, fast: bool) -> Option<c_int> {
    if registered(name) {
        return None;
    }
    // The attribute names live for the process (the registry keeps the pointers).
    let names: Vec<&'static CStr> = ATTRIBUTES
        .iter()
        .map(|a| {
            let c = std::ffi::CString::new(*a).unwrap_or_default();
            &*Box::leak(c.into_boxed_c_str())
        })
        .collect();
    let pointers: &'static [*const c_char] = Box::leak(
        names
            .iter()
            .map(|c| c.as_ptr())
            .collect::<Vec<_>>()
            .into_boxed_slice(),
    );
    // SAFETY: mjpPlugin is plain data (pointers, ints, optional function pointers), for
    // which all-zero is valid; mjp_defaultPlugin then sets MuJoCo's defaults.
    let mut p: mj::mjpPlugin = unsafe { std::mem::zeroed() };
    // SAFETY: `p` is a valid, writable mjpPlugin.
    unsafe { mj::mjp_defaultPlugin(&mut p) };
    p.name = name.as_ptr();
    p.nattribute = c_int::try_from(pointers.len()).unwrap_or(0);
    p.attributes = pointers.as_ptr();
    p.capabilityflags = mj::mjtPluginCapabilityBit::mjPLUGIN_SENSOR as c_int;
    p.needstage = if fast {
        mj::mjtStage::mjSTAGE_POS
    } else {
        mj::mjtStage::mjSTAGE_ACC
    } as c_int;
    p.nstate = Some(nstate);
    p.nsensordata = Some(nsensordata);
    p.init = Some(if fast { init_fast } else { init });
    p.destroy = Some(destroy);
    p.copy = Some(copy);
    p.reset = Some(reset);
    p.compute = Some(compute);
    p.advance = Some(advance);
    // SAFETY: `p` is fully set; its strings and attribute table are 'static.
    let slot = unsafe { mj::mjp_registerPlugin(&p) };
    Some(slot)
}

extern "C" fn register_on_load() {
    if catch_unwind(register).is_err() {
        eprintln!(
            "{}: internal error (panic) while registering",
            PLUGIN_NAME.to_string_lossy()
        );
    }
}

/// Runs [`register`] when the library is loaded (`mj_loadPluginLibrary`, `dlopen`).
#[used]
#[link_section = ".init_array"]
static REGISTER_ON_LOAD: extern "C" fn() = register_on_load;
