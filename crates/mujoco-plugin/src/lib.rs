//! # metab-mujoco-plugin: the `metab.energy` MuJoCo sensor plugin (3.17.0 and 4.2.0)
//!
//! A MuJoCo engine plugin (cdylib) that gives any MJCF with `<muscle>` actuators a
//! metabolic-power sensor computed with metab's energy models (UMB03 by default; UMB10,
//! UCHIDA16, BHARGAVA04), through the engine-independent mapping of
//! [`metab_mujoco_map`] (MuJoCo 3.x's force-length curve). It registers itself when the
//! library is loaded (`mujoco.mj_loadPluginLibrary(path)` in Python); loading it twice,
//! from any path, registers it once. One library serves MuJoCo 3.17.0 and 4.2.0: it links
//! no libmujoco, checks the `mj_version()` of the one the process runs and registers the
//! callbacks of that release's binding ([`sys`]), or nothing, with one message, under any
//! other release.
//!
//! ```xml
//! <extension>
//!   <plugin plugin="metab.energy">
//!     <instance name="energy">
//!       <!-- either the TOML of `metab mujoco-muscles --muscles` ... -->
//!       <!-- <config key="muscles" value="models/arm-muscles.toml"/> -->
//!       <!-- ... or the same settings as attributes: -->
//!       <config key="model" value="umb03"/>          <!-- umb10, uchida16, bhargava04 -->
//!       <config key="aerobic_factor" value="1.5"/>   <!-- S -->
//!       <config key="basal" value="0"/>              <!-- W added to the whole body -->
//!       <config key="ft" value="biceps:55 triceps:60"/>  <!-- %FT by actuator -->
//!       <config key="ft_default" value="50"/>
//!       <config key="mass" value="biceps:0.3"/>      <!-- kg; others F0/σ·ρ·L0 -->
//!       <config key="terms" value="true"/>
//!       <config key="energy" value="true"/>
//!     </instance>
//!   </plugin>
//! </extension>
//! <sensor><plugin name="metab" instance="energy"/></sensor>
//! ```
//!
//! The sensor's values ([`instance::Instance`]): whole-body power (W), then each
//! measured actuator's power (W), then with `terms` the activation, maintenance,
//! shortening/lengthening heat and CE work (W, all muscles), then with `energy` the
//! integrated whole-body energy (J; plugin state, zero after `mj_resetData`).
//!
//! `metab.energy` is computed at the acceleration stage, from `actuator_force`. The same
//! library registers `metab.energy.fast`: the same sensor (same attributes, the same
//! values within rounding) computed at the position stage, without the
//! `mj_rnePostConstraint` MuJoCo runs for acceleration-stage sensors, with the velocity
//! and force worked out as MuJoCo will (`position`). It refuses `actearly` muscles and
//! tendons with actuator force limits, sees a control set after `mj_step1` a step late,
//! and sees none of `mjd_transitionFD`'s ctrl, act and qvel perturbations.
//!
//! Measured: actuators with muscle dynamics and muscle gain and a muscle bias or none;
//! others are left out with one warning at model load. A bad configuration makes the
//! model fail to compile (or `mjData` fail to be made) with a message on stderr naming
//! the attribute.

#![warn(missing_docs)]

pub mod config;
mod ffi;
pub mod instance;
mod position;
pub mod sys;

pub use config::{Config, ConfigError, ATTRIBUTES};
pub use ffi::{is_registered, mujoco_release, register, FAST_PLUGIN_NAME, PLUGIN_NAME};
pub use instance::{ActuatorView, Instance};

#[cfg(feature = "python")]
mod python;
