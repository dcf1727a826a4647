//! Raw FFI bindings to MuJoCo 2.2.2 as shipped by Debian (`libmujoco-dev`: headers in
//! `/usr/include/mujoco`, `libmujoco.so.2.2.2`).
//!
//! * `src/bindings_2_2_2.rs` is bindgen output for `mujoco.h`,
//!   `mjmodel.h`, `mjdata.h` and `mjtnum.h` (visualisation, rendering and UI left out),
//!   generated once by `scripts/regen-mujoco-bindings` and checked in: building this crate
//!   needs no libclang.
//! * Compile-time asserts tie the Rust layout of [`mjModel`], [`mjData`], [`mjOption`],
//!   [`mjContact`] and [`mjVFS`] to `sizeof()` as the C compiler computed it from the same
//!   headers (`layout_2_2_2.rs`), and [`mjVERSION_HEADER`] to 222. The library version is
//!   checked at run time by the safe crate (`mj_version() == 222`).
//! * The `mjg_*` functions come from `src/guard.c`: MuJoCo calls run with an error handler
//!   that turns `mju_error` into an error return instead of `exit(1)` (see that file and the
//!   `mujoco22` crate docs for what MuJoCo 2.2.2 does after an error).
//!
//! Linking: `MUJOCO_LIB_DIR` overrides the library directory, `MUJOCO_INCLUDE_DIR` the header
//! directory (see `build.rs`).
//!
//! Everything here is `unsafe` to call; use the `mujoco22` crate instead.
//!
//! ```
//! // The one call that needs no model: the library's version.
//! assert_eq!(unsafe { mujoco22_sys::mj_version() }, 222);
//! ```

#![allow(non_upper_case_globals, non_camel_case_types, non_snake_case)]
#![allow(clippy::all)]

use core::ffi::{c_char, c_int, c_void};

mod bindings {
    #![allow(
        non_upper_case_globals,
        non_camel_case_types,
        non_snake_case,
        dead_code
    )]
    #![allow(clippy::all, missing_docs, rustdoc::all)]
    include!("bindings_2_2_2.rs");
}

pub use bindings::*;

/// `sizeof()` of the main MuJoCo 2.2.2 structs as the C compiler computed them.
pub mod layout {
    include!("layout_2_2_2.rs");
}

/// The MuJoCo version these bindings were generated for, as `mj_version()` reports it.
pub const MJ_VERSION_EXPECTED: c_int = 222;

const _: () = assert!(
    mjVERSION_HEADER == 222,
    "bindings are not from MuJoCo 2.2.2 headers"
);
const _: () = assert!(core::mem::size_of::<mjModel>() == layout::SIZEOF_MJMODEL);
const _: () = assert!(core::mem::size_of::<mjData>() == layout::SIZEOF_MJDATA);
const _: () = assert!(core::mem::size_of::<mjOption>() == layout::SIZEOF_MJOPTION);
const _: () = assert!(core::mem::size_of::<mjContact>() == layout::SIZEOF_MJCONTACT);
const _: () = assert!(core::mem::size_of::<mjVFS>() == layout::SIZEOF_MJVFS);
const _: () = assert!(
    core::mem::size_of::<mjtNum>() == 8,
    "MuJoCo built with float mjtNum"
);

extern "C" {
    /// Install the guard's `mju_user_error` and `mju_user_warning` handlers (process-wide).
    /// Call once, before any other MuJoCo call.
    pub fn mjg_install_handlers();

    /// Number of `mju_warning` messages on this thread since the last [`mjg_take_warnings`].
    pub fn mjg_pending_warnings() -> c_int;

    /// Number of `mju_warning` messages on this thread since the last call; copies the last
    /// one (NUL-terminated, truncated to `msg_sz`) into `msg` and clears the count.
    pub fn mjg_take_warnings(msg: *mut c_char, msg_sz: c_int) -> c_int;

    /// Copy the message of the last `mju_error` caught by a guarded call on this thread
    /// (NUL-terminated, truncated to `msg_sz`) into `msg`.
    pub fn mjg_last_error(msg: *mut c_char, msg_sz: c_int);

    /// `mj_step` under the error guard. Returns 0, or 1 after `mju_error` (message from
    /// [`mjg_last_error`]); `d` is then inconsistent (its stack may be marked in use).
    pub fn mjg_step(m: *const mjModel, d: *mut mjData) -> c_int;
    /// `mj_step1` under the error guard (see [`mjg_step`]).
    pub fn mjg_step1(m: *const mjModel, d: *mut mjData) -> c_int;
    /// `mj_step2` under the error guard (see [`mjg_step`]).
    pub fn mjg_step2(m: *const mjModel, d: *mut mjData) -> c_int;
    /// `mj_forward` under the error guard (see [`mjg_step`]).
    pub fn mjg_forward(m: *const mjModel, d: *mut mjData) -> c_int;
    /// `mj_resetData` under the error guard (see [`mjg_step`]).
    pub fn mjg_resetData(m: *const mjModel, d: *mut mjData) -> c_int;
    /// `*out = mj_makeData(m)` under the error guard; `*out` is NULL after an error, and may
    /// be NULL without one (MuJoCo then issued a warning: sizes too large).
    pub fn mjg_makeData(m: *const mjModel, out: *mut *mut mjData) -> c_int;
    /// `mj_copyData(dest, m, src)` under the error guard (see [`mjg_step`]).
    pub fn mjg_copyData(dest: *mut mjData, m: *const mjModel, src: *const mjData) -> c_int;
    /// `mj_makeEmptyFileVFS` plus a copy of `size` bytes from `data`, under the error guard.
    /// `*status`: 0 success, 1 VFS full, 2 repeated name, -1 file not found after creation.
    pub fn mjg_vfs_add_buffer(
        vfs: *mut mjVFS,
        filename: *const c_char,
        data: *const c_void,
        size: c_int,
        status: *mut c_int,
    ) -> c_int;
}
