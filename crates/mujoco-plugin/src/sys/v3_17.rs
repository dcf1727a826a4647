//! MuJoCo 3.17.0: mujoco-rs's types (its bindgen output of the 3.17.0 headers), checked
//! here against the sizes and offsets the C compiler gives (`layout_3_17_0.rs`, from
//! `scripts/regen-plugin-bindings 3.17.0`), and the functions the plugin calls.

use std::ffi::{c_char, c_int};

/// The plugin's callbacks on these types (`src/glue.rs`, compiled once per release).
#[allow(clippy::duplicate_mod)]
#[path = "../glue.rs"]
pub(crate) mod glue;

use crate::sys::v3_17 as mj;

pub use mujoco_rs::mujoco_c::{
    mjContact, mjData, mjModel, mjOption, mjpPlugin, mjtBias, mjtDisableBit, mjtDyn, mjtEnableBit,
    mjtGain, mjtPluginCapabilityBit, mjtSensor, mjtStage, mjtTrn,
};

/// `mjVERSION_HEADER` of the headers these types are from.
pub const VERSION: c_int = 3_017_000;

include!("layout_3_17_0.rs");

crate::sys::mujoco_functions! {
    mj_getPluginConfig(m: *const mjModel, plugin_id: c_int, attrib: *const c_char) -> *const c_char;
    mjp_getPlugin(name: *const c_char, slot: *mut c_int) -> *const mjpPlugin;
    mjp_defaultPlugin(plugin: *mut mjpPlugin);
    mjp_registerPlugin(plugin: *const mjpPlugin) -> c_int;
}
