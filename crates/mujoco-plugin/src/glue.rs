//! The plugin's glue to one MuJoCo release: the `mjpPlugin` callbacks and what they
//! read of `mjModel` and `mjData`. This one source is compiled once per binding
//! (`crate::sys::v3_17::glue` and `crate::sys::v4_2::glue`), each time with `mj` that release's
//! types and functions ([`crate::sys`]); everything else about the sensor
//! ([`crate::instance`], [`crate::position`], [`crate::config`]) is shared.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::Arc;

use metab_mujoco_map::{ActuatorParams, GAIN_PARAMS};

use super::mj;
use crate::config::{Config, ConfigError, ATTRIBUTES};
use crate::ffi::{
    guard, say, to_usize, warn_ignored_once, warn_sleep_once, Attached, FastStates, BAD_CONFIG_DIM,
    FAST_PLUGIN_NAME, PLUGIN_NAME,
};
use crate::instance::{ActuatorView, Instance};
use crate::position::{FastModel, MuscleParams, ReadMuscle, Refused, StepData};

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
            let muscles: Result<Vec<ReadMuscle>, Refused> = inst
                .measured_ids()
                .into_iter()
                .zip(inst.names())
                // SAFETY: as above.
                .map(|(i, name)| unsafe { read(m, i, name) })
                .collect();
            match muscles {
                Ok(v) => Some(FastModel::new(&v)),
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
        warn_ignored_once(m as usize, instance, &inst);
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
                    warn_sleep_once(m as usize, instance);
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
                    let step = step_data(m, d);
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

/// Whether a plugin named `name` is registered with MuJoCo.
pub(crate) fn registered(name: &CStr) -> bool {
    // SAFETY: a NUL-terminated name; a NULL slot pointer is allowed.
    !unsafe { mj::mjp_getPlugin(name.as_ptr(), std::ptr::null_mut()) }.is_null()
}

/// Registers `metab.energy` and `metab.energy.fast` ([`crate::register`]).
pub(crate) fn register() -> Option<c_int> {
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

fn to_u32(i: c_int) -> u32 {
    u32::try_from(i).unwrap_or(0)
}

/// Reads actuator `i` (a measured muscle named `name`) of `m`.
///
/// # Safety
/// `m` must be a valid compiled `mjModel` and `i < nactuator`.
unsafe fn read(m: *const mj::mjModel, i: usize, name: &str) -> Result<ReadMuscle, Refused> {
    // SAFETY: as the caller promises: the per-actuator arrays have `nactuator` rows
    // (gainprm/biasprm 10 wide, forcerange 2), the per-output ones (lengthrange 2,
    // acc0 1) `nout` rows with `outadr < nout`, the tendon ones `ntendon` rows with
    // `trnid[2i] < ntendon` for a tendon transmission.
    unsafe {
        let model = &*m;
        let refuse = |problem| Refused {
            actuator: name.to_string(),
            problem,
        };
        if *model.actuator_actearly.add(i) {
            return Err(refuse(
                "has actearly=\"true\" (its force uses the next activation)",
            ));
        }
        if *model.actuator_trntype.add(i) == mj::mjtTrn::mjTRN_TENDON as c_int {
            let tendon = usize::try_from(*model.actuator_trnid.add(2 * i)).unwrap_or(0);
            if *model.tendon_actfrclimited.add(tendon) {
                return Err(refuse(
                    "is on a tendon with actuatorfrcrange (the force is scaled by all \
                     actuators on it)",
                ));
            }
        }
        let out_adr = to_u32(*model.actuator_outadr.add(i));
        let prm = |p: *const f64| {
            let mut a = [0.0; 9];
            a.copy_from_slice(std::slice::from_raw_parts(p.add(i * 10), 9));
            a
        };
        let lr =
            std::slice::from_raw_parts(model.actuator_lengthrange.add(2 * out_adr as usize), 2);
        let fr = std::slice::from_raw_parts(model.actuator_forcerange.add(2 * i), 2);
        let limited = *model.actuator_forcelimited.add(i);
        let group = *model.actuator_group.add(i);
        let gain = prm(model.actuator_gainprm);
        let muscle_bias = *model.actuator_biastype.add(i) == mj::mjtBias::mjBIAS_MUSCLE as c_int;
        let mut params = MuscleParams::new(
            [lr[0], lr[1]],
            *model.actuator_acc0.add(out_adr as usize),
            &gain,
            &prm(model.actuator_biasprm),
        );
        if !muscle_bias {
            params.p_neg_force_fpmax = 0.0;
        }
        let (force_lo, force_hi) = if limited {
            (fr[0], fr[1])
        } else {
            (f64::NEG_INFINITY, f64::INFINITY)
        };
        Ok(ReadMuscle {
            params,
            lce_opt: (lr[1] - lr[0]) / (gain[1] - gain[0]),
            force_lo,
            force_hi,
            out_adr,
            act_adr: to_u32(*model.actuator_actadr.add(i) + *model.actuator_actnum.add(i) - 1),
            ctrl_adr: to_u32(*model.actuator_ctrladr.add(i)),
            group_bit: if (0..=30).contains(&group) {
                1 << group
            } else {
                0
            },
        })
    }
}

/// The `mjData` arrays [`FastModel::states`] reads, and the model's
/// `opt.disableactuator`, read once per step.
///
/// # Safety
/// `m` and `d` must be valid, and stay so (their arrays unmoved) while the result is
/// used.
unsafe fn step_data(m: *const mj::mjModel, d: *const mj::mjData) -> StepData {
    // SAFETY: as the caller promises.
    unsafe {
        let d = &*d;
        StepData {
            rownnz: d.moment_rownnz,
            rowadr: d.moment_rowadr,
            colind: d.moment_colind,
            moment: d.actuator_moment,
            qvel: d.qvel,
            length: d.actuator_length,
            act: d.act,
            ctrl: d.ctrl,
            disableactuator: (*m).opt.disableactuator,
        }
    }
}

/// Whether actuation is disabled (`mjDSBL_ACTUATION`): MuJoCo 3.17 then leaves
/// `actuator_velocity` and `actuator_force` at 0.
fn actuation_disabled(model: &mj::mjModel) -> bool {
    model.opt.disableflags & mj::mjtDisableBit::mjDSBL_ACTUATION as c_int != 0
}

/// Whether sleeping is enabled (then a sleeping actuator's force is 0, which this
/// variant does not reproduce).
///
/// # Safety
/// `m` must be a valid `mjModel`.
unsafe fn sleep_enabled(m: *const mj::mjModel) -> bool {
    // SAFETY: as the caller promises.
    unsafe { (*m).opt.enableflags & mj::mjtEnableBit::mjENBL_SLEEP as c_int != 0 }
}
