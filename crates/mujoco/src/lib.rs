//! A small safe binding to MuJoCo 2.2.2 as shipped by Debian (`libmujoco-dev`), over the raw
//! FFI of [`mujoco22_sys`].
//!
//! * [`Model`]: a compiled MJCF model, loaded from a file or a string, immutable,
//!   `Send + Sync`; name ↔ id lookups, sizes, options, body masses, custom numeric fields.
//! * [`Data`]: the state of one simulation of a model, `Send`; holds an `Arc<Model>`.
//!   [`Data::step`], [`Data::step1`]/[`Data::step2`] (set controls in between),
//!   [`Data::forward`], [`Data::reset`]; cheap copies ([`Clone`], [`Data::copy_from`]);
//!   array views of state, controls, applied forces and results; contacts and their forces;
//!   MuJoCo's warning counters.
//! * Actuator parameters ([`Model::actuator_kinds`], [`Model::actuator_gainprm`],
//!   [`Model::actuator_lengthrange`], …) and MuJoCo's own muscle curves ([`muscle_gain`],
//!   [`muscle_bias`], [`muscle_dynamics`]), for code that reads `<muscle>` actuators.
//! * [`Error`]: every failure as a typed value, MuJoCo's own message included.
//!
//! ```
//! use std::sync::Arc;
//! use mujoco22::{Data, Model};
//!
//! # fn main() -> Result<(), mujoco22::Error> {
//! let xml = r#"
//! <mujoco>
//!   <size njmax="20" nconmax="5" nstack="2000"/>
//!   <option timestep="0.001"/>
//!   <worldbody>
//!     <body name="pendulum">
//!       <joint name="hinge" type="hinge" axis="0 1 0"/>
//!       <geom type="capsule" fromto="0 0 0 0 0 -0.5" size="0.02" mass="1"/>
//!     </body>
//!   </worldbody>
//!   <actuator><motor name="torque" joint="hinge"/></actuator>
//! </mujoco>"#;
//! let model = Arc::new(Model::from_xml_str(xml)?);
//! let mut data = Data::new(&model)?;
//! let hinge = model.joint_id("hinge")?;
//! data.qpos_mut()[model.joint_qpos_index(hinge)?] = 0.3; // rad
//!
//! let torque = model.actuator_id("torque")?;
//! for _ in 0..100 {
//!     data.step1()?;
//!     let angle = data.qpos()[0];
//!     data.ctrl_mut()[torque] = -2.0 * angle; // a PD-free spring, N·m
//!     data.step2()?;
//! }
//! assert!((data.time() - 0.1).abs() < 1e-12);
//! assert!(data.qpos()[0] < 0.3); // it swung back
//! assert!(!data.has_warnings());
//! # Ok(())
//! # }
//! ```
//!
//! # Errors and warnings in MuJoCo 2.2.2
//!
//! MuJoCo reports irrecoverable errors with `mju_error`. Without a handler it prints, waits
//! for Enter and calls `exit(1)`. With `mju_user_error` set it calls the handler and, if the
//! handler returns, returns to the caller, which carries on: `mj_stackAlloc` hands out memory
//! past the end of the stack after "Stack overflow", `mj_copyData` copies between buffers of
//! different sizes (`engine_util_errmem.c`, `engine_io.c` at tag 2.2.2); the docs say the
//! handler must not return. So this crate installs (once per process) a handler, written in
//! C in `mujoco22-sys/src/guard.c`, that never returns to MuJoCo: every simulation call runs
//! under a `setjmp` guard, the handler `longjmp`s back to it over MuJoCo's C frames only, and
//! the call returns [`Error::Engine`] with MuJoCo's message. The [`Data`] is then poisoned
//! (further steps return [`Error::Poisoned`] until [`Data::reset`] or [`Data::copy_from`]);
//! the [`Model`] is untouched (MuJoCo only reads it). An `mju_error` outside a guarded call
//! (possible only in the MJCF parser, on out-of-memory or an internal "should not occur"
//! check) prints the message on stderr and aborts: jumping over the parser's C++ frames would
//! leave its mutex locked.
//!
//! Model loading does not use the handler: `mj_loadXML` reports parse and compile errors
//! through its error buffer (the compiler intercepts engine errors raised by its test step
//! with its own thread-local handler), which becomes [`Error::Load`]; compiler warnings
//! become [`Model::load_warning`].
//!
//! Warnings come in two forms. Each Data counts them by kind ([`Data::warning`],
//! [`Warning`]): contact list or constraint buffer full, bad numbers in qpos/qvel/qacc/ctrl,
//! singular inertia. MuJoCo also sends a message through `mju_warning` the first time a kind
//! is counted; the handler stores it and the Data keeps the last one
//! ([`Data::last_warning_message`]) instead of MuJoCo printing it. Note that on a bad qpos,
//! qvel or qacc MuJoCo 2.2.2 *resets the Data* (time 0, qpos0) and carries on, so a diverging
//! simulation shows up only in these counters: check them.
//!
//! # Threads
//!
//! `Model: Send + Sync`, `Data: Send` (not `Sync`). Step many Data off one `Arc<Model>` on
//! as many threads as you like: MuJoCo keeps no global state during simulation (this crate
//! sets none of its global `mjcb_*` callbacks), and results are bit-identical to a
//! sequential run. Loading is serialised by a global lock (MuJoCo 2.2.2's parser keeps a
//! global "last model" under its own mutex as well).
//!
//! # Memory sizes
//!
//! A Data holds `nstack` mjtNums of stack and buffers for `njmax` constraints and `nconmax`
//! contacts. MuJoCo 2.2's defaults give megabytes per Data (a clone then costs ~230 µs
//! instead of ~5 µs), so MJCF files meant for many copies set a compact
//! `<size njmax=… nconmax=… nstack=…>`; [`Data::memory_use`] reports the peaks to size them.
//!
//! # The physics interface for the layers above
//!
//! The gait layer should use only what this crate's public API offers, whose signatures
//! mention no raw MuJoCo type: [`Model`] loading, sizes, [`Model::timestep`], name lookups,
//! [`Model::numeric`], body masses; [`Data`] steps, state and control views, applied
//! forces, tendon lengths and velocities, actuator forces, site and body poses, contacts and
//! [`Data::contact_force`], [`Data::energy`], warnings. A MuJoCo 3.x backend (for example
//! over mujoco-rs) can then offer the same types and methods under another crate, and the
//! gait code can switch with a dependency rename. (The two cannot be linked into one
//! process: both export the same C symbols.)

#![warn(missing_docs)]

mod actuator;
mod contact;
mod data;
mod error;
mod guard;
mod kind;
mod mjcf;
mod model;
mod precheck;
mod vfs;
mod warning;

pub use actuator::{
    muscle_bias, muscle_dynamics, muscle_gain, ActuatorKinds, BiasKind, DynKind, GainKind,
    TransmissionKind, BIAS_PARAMS, DYN_PARAMS, GAIN_PARAMS,
};
pub use contact::Contact;
pub use data::{Data, Energy, MemoryUse};
pub use error::{Error, Result};
pub use kind::ObjKind;
pub use mjcf::{Mjcf, MAX_INCLUDE_DEPTH};
pub use model::{JointKind, MemorySizes, Model};
pub use warning::{Warning, WarningStat};

/// MuJoCo version the linked library reports (`mj_version()`, 222 for 2.2.2) and its
/// version string (`mj_versionString()`).
pub fn version() -> (i32, String) {
    guard::raw_version()
}

/// The version this crate requires from [`version`].
pub const REQUIRED_VERSION: i32 = mujoco22_sys::MJ_VERSION_EXPECTED;
