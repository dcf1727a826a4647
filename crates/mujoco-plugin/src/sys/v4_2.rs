//! MuJoCo 4.2.0: our bindgen output of the 4.2.0 headers (`bindings_4_2_0.rs`, with
//! bindgen's size and offset asserts) checked again against the C compiler's sizes and
//! offsets (`layout_4_2_0.rs`), both from `scripts/regen-plugin-bindings 4.2.0`, and the
//! functions the plugin calls.

use std::ffi::{c_char, c_int};

/// The plugin's callbacks on these types (`src/glue.rs`, compiled once per release).
#[allow(clippy::duplicate_mod)]
#[path = "../glue.rs"]
pub(crate) mod glue;

use crate::sys::v4_2 as mj;

#[allow(
    non_camel_case_types,
    non_snake_case,
    non_upper_case_globals,
    dead_code,
    missing_docs,
    clippy::all
)]
#[path = "bindings_4_2_0.rs"]
mod bindings;

pub use bindings::{
    mjContact, mjData, mjModel, mjOption, mjpPlugin, mjtBias, mjtDisableBit, mjtDyn, mjtEnableBit,
    mjtGain, mjtPluginCapabilityBit, mjtSensor, mjtStage, mjtTrn,
};

/// `mjVERSION_HEADER` of the headers these types are from.
pub const VERSION: c_int = 4_002_000;
const _: () = assert!(bindings::mjVERSION_HEADER as c_int == VERSION);

include!("layout_4_2_0.rs");

crate::sys::mujoco_functions! {
    mj_getPluginConfig(m: *const mjModel, plugin_id: c_int, attrib: *const c_char) -> *const c_char;
    mjp_getPlugin(name: *const c_char, slot: *mut c_int) -> *const mjpPlugin;
    mjp_defaultPlugin(plugin: *mut mjpPlugin);
    mjp_registerPlugin(plugin: *const mjpPlugin) -> c_int;
}
