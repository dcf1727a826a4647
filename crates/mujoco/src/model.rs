//! [`Model`]: a compiled MJCF model (`mjModel`), immutable after loading.

use std::ffi::{c_char, c_int, CStr, CString};
use std::fmt;
use std::ops::Range;
use std::os::unix::ffi::OsStrExt;
use std::path::Path;
use std::ptr::NonNull;
use std::sync::Mutex;

use mujoco22_sys as sys;

use crate::actuator::{
    self, ActuatorKinds, DynKind, TransmissionKind, BIAS_PARAMS, DYN_PARAMS, GAIN_PARAMS,
};
use crate::error::{Error, Result};
use crate::guard::{self, buf_to_string, MSG_SIZE};
use crate::kind::ObjKind;
use crate::mjcf::Mjcf;
use crate::vfs::{AddError, Vfs};

/// Serialises model loading. MuJoCo 2.2.2's `mj_loadXML` already holds a global mutex around
/// its parser and compiler (`xml_api.cc`: one global "last model" kept for `mj_saveLastXML`,
/// and `srand(123)` in the compiler); this lock also covers our own check-then-load sequence
/// and the draining of the thread's warnings, so loading from many threads is safe.
static LOAD_LOCK: Mutex<()> = Mutex::new(());

/// Name of the in-memory file that [`Model::from_xml_str`] loads.
const STRING_MODEL_NAME: &CStr = c"mujoco22_string_model.xml";

/// Kind of a joint (MuJoCo's `mjtJoint`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Free joint: 7 qpos (position, unit quaternion), 6 dofs.
    Free,
    /// Ball joint: 4 qpos (unit quaternion), 3 dofs.
    Ball,
    /// Slide joint: 1 qpos (m), 1 dof.
    Slide,
    /// Hinge joint: 1 qpos (rad), 1 dof.
    Hinge,
}

/// A compiled MuJoCo model.
///
/// Immutable after loading: no method gives `&mut` access, and every MuJoCo function it is
/// passed to takes `const mjModel*`. It is therefore `Send + Sync`; share it between threads
/// with an [`Arc`](std::sync::Arc), one [`Data`](crate::Data) per thread.
///
/// Counts and ids are `usize`; ids index the arrays of their kind (body 0 is the world).
pub struct Model {
    raw: NonNull<sys::mjModel>,
    load_warning: Option<String>,
}

// SAFETY: Model owns its mjModel exclusively (freed only in Drop) and never mutates it after
// loading; MuJoCo reads it through `const mjModel*` only. Moving the owner to another thread
// is therefore sound.
unsafe impl Send for Model {}
// SAFETY: shared access is read-only on both sides (Rust getters and MuJoCo's const
// functions); MuJoCo keeps no per-model mutable state elsewhere.
unsafe impl Sync for Model {}

impl Model {
    /// Load and compile an MJCF (or URDF) file.
    ///
    /// The file and every file it includes are checked first ([`Mjcf::read`]: parsed as
    /// XML, numbers MuJoCo 2.2 hangs on refused), and the model is compiled from the text
    /// with its includes spliced in, each resolved against the folder of the file that
    /// includes it, so the working directory does not matter.
    ///
    /// # Errors
    /// [`Error::Version`] if libmujoco is not 2.2.2; [`Error::Load`] if the file is
    /// missing, malformed, refused by the check, or does not compile (MuJoCo's message).
    pub fn from_xml_file(path: impl AsRef<Path>) -> Result<Model> {
        let path = path.as_ref();
        // a file that is not text, or not well-formed XML, is left to MuJoCo's own message
        // (after the text scan for numbers it hangs on)
        let text = std::fs::read_to_string(path);
        if let Ok(text) = &text {
            if !crate::mjcf::well_formed(text) {
                let origin = path.display().to_string();
                if let Some(message) = crate::precheck::refuse_text(text) {
                    return Err(Error::Load { origin, message });
                }
                let c_path =
                    CString::new(path.as_os_str().as_bytes()).map_err(|_| Error::Load {
                        origin: origin.clone(),
                        message: "path contains a NUL byte".into(),
                    })?;
                return Model::load(&c_path, None, origin);
            }
        }
        if text.is_err() {
            let origin = path.display().to_string();
            let c_path = CString::new(path.as_os_str().as_bytes()).map_err(|_| Error::Load {
                origin: origin.clone(),
                message: "path contains a NUL byte".into(),
            })?;
            return Model::load(&c_path, None, origin);
        }
        Model::from_mjcf(&Mjcf::read(path)?)
    }

    /// Compile a checked MJCF ([`Mjcf`]): its text through MuJoCo's virtual file system,
    /// named as its main file, so that asset files (meshes, textures) resolve against that
    /// file's folder as they would from the file itself.
    ///
    /// # Errors
    /// As [`Model::from_xml_file`].
    pub fn from_mjcf(mjcf: &Mjcf) -> Result<Model> {
        let origin = mjcf.origin().to_owned();
        let load_err = |message: String| Error::Load {
            origin: origin.clone(),
            message,
        };
        if mjcf.text().trim().is_empty() {
            return Err(load_err("empty MJCF".into()));
        }
        guard::check_version()?;
        let (vfs_name, filename) = match mjcf.path() {
            Some(p) => {
                let name = p
                    .file_name()
                    .ok_or_else(|| load_err("the path has no file name".into()))?;
                let c = |b: &[u8]| {
                    CString::new(b).map_err(|_| load_err("path contains a NUL byte".into()))
                };
                (c(name.as_bytes())?, c(p.as_os_str().as_bytes())?)
            }
            None => (STRING_MODEL_NAME.to_owned(), STRING_MODEL_NAME.to_owned()),
        };
        let mut vfs = Vfs::new();
        vfs.add(&vfs_name, mjcf.text().as_bytes()).map_err(|e| {
            load_err(match e {
                AddError::TooLarge => "MJCF longer than 2 GiB".into(),
                AddError::Refused(m) => m,
            })
        })?;
        Model::load(&filename, Some(&vfs), origin)
    }

    /// Load and compile an MJCF model given as a string, through MuJoCo's virtual file system
    /// (MuJoCo 2.2 has no string loader). Files the model includes are read (and checked)
    /// relative to the working directory.
    ///
    /// # Errors
    /// As [`Model::from_xml_file`]; an empty (or all-whitespace) string is an [`Error::Load`].
    pub fn from_xml_str(xml: &str) -> Result<Model> {
        let origin = "<string>";
        if xml.trim().is_empty() {
            return Err(Error::Load {
                origin: origin.into(),
                message: "empty MJCF string".into(),
            });
        }
        if !crate::mjcf::well_formed(xml) {
            if let Some(message) = crate::precheck::refuse_text(xml) {
                return Err(Error::Load {
                    origin: origin.into(),
                    message,
                });
            }
            guard::check_version()?;
            let mut vfs = Vfs::new();
            vfs.add(STRING_MODEL_NAME, xml.as_bytes())
                .map_err(|e| Error::Load {
                    origin: origin.into(),
                    message: match e {
                        AddError::TooLarge => "MJCF string longer than 2 GiB".into(),
                        AddError::Refused(m) => m,
                    },
                })?;
            return Model::load(STRING_MODEL_NAME, Some(&vfs), origin.into());
        }
        Model::from_mjcf(&Mjcf::from_text(xml, Path::new(""), origin)?)
    }

    /// Sets the simulation timestep (`opt.timestep`) of a model not yet shared, as
    /// `<option timestep>` would have (for timestep studies; issue #26, item 6).
    ///
    /// # Errors
    /// [`Error::Load`] (naming the value) if `timestep_s` is not finite and > 0.
    pub fn set_timestep(&mut self, timestep_s: f64) -> Result<()> {
        if !(timestep_s.is_finite() && timestep_s > 0.0) {
            return Err(Error::Load {
                origin: "--timestep".into(),
                message: format!("the timestep {timestep_s} s must be finite and > 0"),
            });
        }
        // SAFETY: self.raw is a valid mjModel owned by self; `&mut self` means no other
        // reference to it exists (a shared Model is behind an Arc and cannot be borrowed
        // mutably), so writing one plain f64 field cannot race with MuJoCo reading it.
        unsafe { self.raw.as_mut().opt.timestep = timestep_s };
        Ok(())
    }

    fn load(filename: &CStr, vfs: Option<&Vfs>, origin: String) -> Result<Model> {
        guard::check_version()?;
        let _lock = LOAD_LOCK
            .lock()
            .unwrap_or_else(|poison| poison.into_inner());
        let _stale = guard::take_warnings();
        let mut err = [0 as c_char; MSG_SIZE];
        let vfs_ptr = vfs.map_or(std::ptr::null(), Vfs::as_ptr);
        // SAFETY: filename is NUL-terminated; vfs_ptr is NULL or a valid mjVFS that outlives
        // the call; err is writable for MSG_SIZE bytes, which is the size passed. mj_loadXML
        // catches parse and compile errors itself (the compiler installs a thread-local
        // longjmp handler) and reports them through err with a NULL return.
        let m = unsafe {
            sys::mj_loadXML(
                filename.as_ptr(),
                vfs_ptr,
                err.as_mut_ptr(),
                MSG_SIZE as c_int,
            )
        };
        let warnings = guard::take_warnings();
        let message = buf_to_string(&err);
        match NonNull::new(m) {
            None => Err(Error::Load {
                origin,
                message: if message.is_empty() {
                    "mj_loadXML failed without a message".into()
                } else {
                    message
                },
            }),
            Some(raw) => {
                let mut notes: Vec<String> = Vec::new();
                if !message.is_empty() {
                    notes.push(message);
                }
                if let Some(w) = warnings.last {
                    notes.push(w);
                }
                Ok(Model {
                    raw,
                    load_warning: (!notes.is_empty()).then(|| notes.join("; ")),
                })
            }
        }
    }

    /// The underlying `mjModel`, read-only (crate-internal).
    pub(crate) fn raw(&self) -> &sys::mjModel {
        // SAFETY: raw is a valid mjModel owned by self for self's lifetime, never mutated.
        unsafe { self.raw.as_ref() }
    }

    /// Pointer for MuJoCo functions taking `const mjModel*`.
    pub(crate) fn as_ptr(&self) -> *const sys::mjModel {
        self.raw.as_ptr()
    }

    /// Warning MuJoCo's compiler (or parser) issued while loading, if any.
    pub fn load_warning(&self) -> Option<&str> {
        self.load_warning.as_deref()
    }

    // ---- sizes ----

    /// Number of generalised coordinates (`nq`).
    pub fn nq(&self) -> usize {
        count(self.raw().nq)
    }
    /// Number of degrees of freedom (`nv`).
    pub fn nv(&self) -> usize {
        count(self.raw().nv)
    }
    /// Number of actuators / controls (`nu`).
    pub fn nu(&self) -> usize {
        count(self.raw().nu)
    }
    /// Number of activation states (`na`).
    pub fn na(&self) -> usize {
        count(self.raw().na)
    }
    /// Number of bodies including the world body (`nbody`).
    pub fn nbody(&self) -> usize {
        count(self.raw().nbody)
    }
    /// Number of joints (`njnt`).
    pub fn njnt(&self) -> usize {
        count(self.raw().njnt)
    }
    /// Number of geoms (`ngeom`).
    pub fn ngeom(&self) -> usize {
        count(self.raw().ngeom)
    }
    /// Number of sites (`nsite`).
    pub fn nsite(&self) -> usize {
        count(self.raw().nsite)
    }
    /// Number of tendons (`ntendon`).
    pub fn ntendon(&self) -> usize {
        count(self.raw().ntendon)
    }
    /// Number of sensors (`nsensor`).
    pub fn nsensor(&self) -> usize {
        count(self.raw().nsensor)
    }
    /// Length of the sensor data vector (`nsensordata`).
    pub fn nsensordata(&self) -> usize {
        count(self.raw().nsensordata)
    }
    /// Number of `<custom><numeric>` fields (`nnumeric`).
    pub fn nnumeric(&self) -> usize {
        count(self.raw().nnumeric)
    }
    /// Number of keyframes (`nkey`).
    pub fn nkey(&self) -> usize {
        count(self.raw().nkey)
    }

    /// Number of objects of `kind`.
    pub fn count(&self, kind: ObjKind) -> usize {
        match kind {
            ObjKind::Body => self.nbody(),
            ObjKind::Joint => self.njnt(),
            ObjKind::Geom => self.ngeom(),
            ObjKind::Site => self.nsite(),
            ObjKind::Tendon => self.ntendon(),
            ObjKind::Actuator => self.nu(),
            ObjKind::Sensor => self.nsensor(),
            ObjKind::Numeric => self.nnumeric(),
            ObjKind::Key => self.nkey(),
        }
    }

    /// Memory sizes from `<size>`: `(nstack, njmax, nconmax)`. `nstack` is in `mjtNum`s
    /// (8 bytes). With MuJoCo 2.2's defaults (njmax 500, nconmax 100, nstack
    /// `max(1000, 5·(njmax+neq+nv)² + 20·(...))`) a `Data` is megabytes and a copy costs
    /// hundreds of µs; the project's models set compact values.
    pub fn memory_sizes(&self) -> MemorySizes {
        let m = self.raw();
        MemorySizes {
            nstack: count(m.nstack),
            njmax: count(m.njmax),
            nconmax: count(m.nconmax),
        }
    }

    // ---- options ----

    /// Integration time step, s (`opt.timestep`; MJCF default 0.002).
    pub fn timestep(&self) -> f64 {
        self.raw().opt.timestep
    }

    /// Gravity, m/s² (`opt.gravity`; MJCF default `0 0 -9.81`).
    pub fn gravity(&self) -> [f64; 3] {
        self.raw().opt.gravity
    }

    /// Whether the model enables energy computation (`<flag energy="enable"/>`), without
    /// which [`Data::energy`](crate::Data::energy) is `None`.
    pub fn energy_enabled(&self) -> bool {
        self.raw().opt.enableflags & (sys::mjtEnableBit_::mjENBL_ENERGY as c_int) != 0
    }

    // ---- names ----

    /// Id of the object of `kind` named `name` (`mj_name2id`).
    ///
    /// # Errors
    /// [`Error::NotFound`] naming kind and name.
    pub fn id(&self, kind: ObjKind, name: &str) -> Result<usize> {
        let not_found = || Error::NotFound {
            kind,
            name: name.to_owned(),
        };
        let c_name = CString::new(name).map_err(|_| not_found())?;
        // SAFETY: the model is valid; c_name is NUL-terminated; mj_name2id only reads.
        let id = unsafe { sys::mj_name2id(self.as_ptr(), kind.raw() as c_int, c_name.as_ptr()) };
        usize::try_from(id).map_err(|_| not_found())
    }

    /// Name of the object of `kind` with id `id` (`mj_id2name`); `None` if it has no name,
    /// the name is not UTF-8, or the id is out of range.
    pub fn name(&self, kind: ObjKind, id: usize) -> Option<&str> {
        if id >= self.count(kind) {
            return None;
        }
        // SAFETY: the model is valid and id is in range; mj_id2name returns NULL or a pointer
        // to a NUL-terminated string inside the model's names buffer, which lives as long as
        // self.
        let p = unsafe { sys::mj_id2name(self.as_ptr(), kind.raw() as c_int, id as c_int) };
        if p.is_null() {
            return None;
        }
        // SAFETY: p is non-NULL, NUL-terminated and valid for self's lifetime (see above).
        let s = unsafe { CStr::from_ptr(p) };
        s.to_str().ok().filter(|s| !s.is_empty())
    }

    /// Id of the joint named `name`.
    ///
    /// # Errors
    /// [`Error::NotFound`].
    pub fn joint_id(&self, name: &str) -> Result<usize> {
        self.id(ObjKind::Joint, name)
    }
    /// Id of the body named `name`.
    ///
    /// # Errors
    /// [`Error::NotFound`].
    pub fn body_id(&self, name: &str) -> Result<usize> {
        self.id(ObjKind::Body, name)
    }
    /// Id of the geom named `name`.
    ///
    /// # Errors
    /// [`Error::NotFound`].
    pub fn geom_id(&self, name: &str) -> Result<usize> {
        self.id(ObjKind::Geom, name)
    }
    /// Id of the site named `name`.
    ///
    /// # Errors
    /// [`Error::NotFound`].
    pub fn site_id(&self, name: &str) -> Result<usize> {
        self.id(ObjKind::Site, name)
    }
    /// Id of the tendon named `name`.
    ///
    /// # Errors
    /// [`Error::NotFound`].
    pub fn tendon_id(&self, name: &str) -> Result<usize> {
        self.id(ObjKind::Tendon, name)
    }
    /// Id of the actuator named `name` (its index in `ctrl` and `actuator_force`).
    ///
    /// # Errors
    /// [`Error::NotFound`].
    pub fn actuator_id(&self, name: &str) -> Result<usize> {
        self.id(ObjKind::Actuator, name)
    }
    /// Id of the sensor named `name`.
    ///
    /// # Errors
    /// [`Error::NotFound`].
    pub fn sensor_id(&self, name: &str) -> Result<usize> {
        self.id(ObjKind::Sensor, name)
    }

    fn check_id(&self, kind: ObjKind, id: usize) -> Result<()> {
        let n = self.count(kind);
        if id < n {
            Ok(())
        } else {
            Err(Error::IdOutOfRange { kind, id, count: n })
        }
    }

    // ---- custom numeric fields ----

    /// Data of the `<custom><numeric name=…>` field `name`.
    ///
    /// # Errors
    /// [`Error::NotFound`] if there is no such field.
    pub fn numeric(&self, name: &str) -> Result<&[f64]> {
        let id = self.id(ObjKind::Numeric, name)?;
        self.numeric_by_id(id)
    }

    /// Data of the numeric field with id `id`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn numeric_by_id(&self, id: usize) -> Result<&[f64]> {
        self.check_id(ObjKind::Numeric, id)?;
        let m = self.raw();
        let adr = self.ints(m.numeric_adr, self.nnumeric())[id];
        let size = self.ints(m.numeric_size, self.nnumeric())[id];
        let all = self.f64s(m.numeric_data, count(m.nnumericdata));
        Ok(&all[count(adr)..count(adr) + count(size)])
    }

    // ---- bodies ----

    /// Mass of each body, kg (`body_mass`, nbody).
    pub fn body_mass(&self) -> &[f64] {
        self.f64s(self.raw().body_mass, self.nbody())
    }

    /// Mass of the subtree rooted at each body, kg (`body_subtreemass`, nbody); entry 0 is the
    /// whole model.
    pub fn body_subtreemass(&self) -> &[f64] {
        self.f64s(self.raw().body_subtreemass, self.nbody())
    }

    /// Id of the parent of body `id` (the world body is its own parent).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn body_parent(&self, id: usize) -> Result<usize> {
        self.check_id(ObjKind::Body, id)?;
        Ok(count(self.ints(self.raw().body_parentid, self.nbody())[id]))
    }

    // ---- joints ----

    /// Kind of joint `id`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn joint_kind(&self, id: usize) -> Result<JointKind> {
        self.check_id(ObjKind::Joint, id)?;
        let t = self.ints(self.raw().jnt_type, self.njnt())[id] as sys::mjtJoint_::Type;
        Ok(match t {
            sys::mjtJoint_::mjJNT_FREE => JointKind::Free,
            sys::mjtJoint_::mjJNT_BALL => JointKind::Ball,
            sys::mjtJoint_::mjJNT_SLIDE => JointKind::Slide,
            _ => JointKind::Hinge,
        })
    }

    /// Index of joint `id`'s first coordinate in `qpos` (`jnt_qposadr`).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn joint_qpos_index(&self, id: usize) -> Result<usize> {
        self.check_id(ObjKind::Joint, id)?;
        Ok(count(self.ints(self.raw().jnt_qposadr, self.njnt())[id]))
    }

    /// Index of joint `id`'s first dof in `qvel`, `qacc`, `qfrc_*` (`jnt_dofadr`).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn joint_dof_index(&self, id: usize) -> Result<usize> {
        self.check_id(ObjKind::Joint, id)?;
        Ok(count(self.ints(self.raw().jnt_dofadr, self.njnt())[id]))
    }

    /// Reference configuration (`qpos0`, nq): what [`Data::reset`](crate::Data::reset) sets.
    pub fn qpos0(&self) -> &[f64] {
        self.f64s(self.raw().qpos0, self.nq())
    }

    // ---- actuators, sensors ----

    /// Control range `[lo, hi]` of actuator `id`, or `None` if it is not `ctrllimited`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn actuator_ctrl_range(&self, id: usize) -> Result<Option<[f64; 2]>> {
        self.check_id(ObjKind::Actuator, id)?;
        let m = self.raw();
        let limited = self.bytes(m.actuator_ctrllimited, self.nu())[id] != 0;
        let r = self.f64s(m.actuator_ctrlrange, 2 * self.nu());
        Ok(limited.then(|| [r[2 * id], r[2 * id + 1]]))
    }

    /// Dynamics, gain and bias kinds of actuator `id` (`actuator_dyntype`, `_gaintype`,
    /// `_biastype`).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn actuator_kinds(&self, id: usize) -> Result<ActuatorKinds> {
        self.check_id(ObjKind::Actuator, id)?;
        let m = self.raw();
        let nu = self.nu();
        Ok(ActuatorKinds {
            dynamics: actuator::dyn_kind(self.ints(m.actuator_dyntype, nu)[id]),
            gain: actuator::gain_kind(self.ints(m.actuator_gaintype, nu)[id]),
            bias: actuator::bias_kind(self.ints(m.actuator_biastype, nu)[id]),
        })
    }

    /// Transmission of actuator `id`: its kind and the id of the joint, tendon or site it
    /// acts on (`actuator_trntype`, `actuator_trnid[2·id]`).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn actuator_transmission(&self, id: usize) -> Result<(TransmissionKind, usize)> {
        self.check_id(ObjKind::Actuator, id)?;
        let m = self.raw();
        let kind = actuator::transmission_kind(self.ints(m.actuator_trntype, self.nu())[id]);
        let target = self.ints(m.actuator_trnid, 2 * self.nu())[2 * id];
        Ok((kind, count(target)))
    }

    /// Gain parameters of actuator `id` (`actuator_gainprm`, mjNGAIN each). For a
    /// `<muscle>`: `range[0], range[1], force, scale, lmin, lmax, vmax, fpmax, fvmax`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn actuator_gainprm(&self, id: usize) -> Result<[f64; GAIN_PARAMS]> {
        self.check_id(ObjKind::Actuator, id)?;
        Ok(self.row(self.raw().actuator_gainprm, id))
    }

    /// Bias parameters of actuator `id` (`actuator_biasprm`, mjNBIAS each; a `<muscle>`
    /// repeats its gain parameters here).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn actuator_biasprm(&self, id: usize) -> Result<[f64; BIAS_PARAMS]> {
        self.check_id(ObjKind::Actuator, id)?;
        Ok(self.row(self.raw().actuator_biasprm, id))
    }

    /// Dynamics parameters of actuator `id` (`actuator_dynprm`, mjNDYN each; a `<muscle>`:
    /// `tau_act, tau_deact` in s).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn actuator_dynprm(&self, id: usize) -> Result<[f64; DYN_PARAMS]> {
        self.check_id(ObjKind::Actuator, id)?;
        Ok(self.row(self.raw().actuator_dynprm, id))
    }

    /// Gear of actuator `id` (`actuator_gear`, 6 each): actuator length is `gear[0]` times
    /// the transmission's length (tendon, joint).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn actuator_gear(&self, id: usize) -> Result<[f64; 6]> {
        self.check_id(ObjKind::Actuator, id)?;
        Ok(self.row(self.raw().actuator_gear, id))
    }

    /// Range of actuator `id`'s length `[min, max]` that the compiler found or was given
    /// (`actuator_lengthrange`); a `<muscle>` maps it onto its `range` of normalised
    /// fibre lengths.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn actuator_lengthrange(&self, id: usize) -> Result<[f64; 2]> {
        self.check_id(ObjKind::Actuator, id)?;
        Ok(self.row(self.raw().actuator_lengthrange, id))
    }

    /// Acceleration of actuator `id`'s transmission from unit force at `qpos0`
    /// (`actuator_acc0`); a `<muscle>` with `force < 0` has peak force `scale / acc0`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn actuator_acc0(&self, id: usize) -> Result<f64> {
        self.check_id(ObjKind::Actuator, id)?;
        Ok(self.f64s(self.raw().actuator_acc0, self.nu())[id])
    }

    /// Index of actuator `id`'s activation in [`Data::act`](crate::Data::act), or `None`
    /// for an actuator without dynamics. MuJoCo 2.2 requires the actuators with dynamics
    /// to come last, so it is `id − (nu − na)`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn actuator_act_index(&self, id: usize) -> Result<Option<usize>> {
        let kinds = self.actuator_kinds(id)?;
        let first = self.nu() - self.na();
        Ok((kinds.dynamics != DynKind::None && id >= first).then(|| id - first))
    }

    /// Force range `[lo, hi]` of actuator `id`, or `None` if it is not `forcelimited`.
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn actuator_force_range(&self, id: usize) -> Result<Option<[f64; 2]>> {
        self.check_id(ObjKind::Actuator, id)?;
        let m = self.raw();
        let limited = self.bytes(m.actuator_forcelimited, self.nu())[id] != 0;
        let r: [f64; 2] = self.row(m.actuator_forcerange, id);
        Ok(limited.then_some(r))
    }

    /// Range of sensor `id`'s values in [`Data::sensordata`](crate::Data::sensordata).
    ///
    /// # Errors
    /// [`Error::IdOutOfRange`].
    pub fn sensor_range(&self, id: usize) -> Result<Range<usize>> {
        self.check_id(ObjKind::Sensor, id)?;
        let m = self.raw();
        let adr = count(self.ints(m.sensor_adr, self.nsensor())[id]);
        let dim = count(self.ints(m.sensor_dim, self.nsensor())[id]);
        Ok(adr..adr + dim)
    }

    // ---- raw array views ----

    /// Row `id` of an `nu x N` actuator array. `id` must have been checked.
    fn row<const N: usize>(&self, ptr: *const f64, id: usize) -> [f64; N] {
        let all = self.f64s(ptr, N * self.nu());
        let mut out = [0.0; N];
        out.copy_from_slice(&all[N * id..N * (id + 1)]);
        out
    }

    fn f64s(&self, ptr: *const f64, len: usize) -> &[f64] {
        if len == 0 || ptr.is_null() {
            return &[];
        }
        // SAFETY: ptr points into the model's buffer to an array of `len` mjtNum whose shape
        // comes from mjmodel.h; the buffer lives as long as self and is never mutated.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }

    fn ints(&self, ptr: *const c_int, len: usize) -> &[c_int] {
        if len == 0 || ptr.is_null() {
            return &[];
        }
        // SAFETY: as in f64s, for an int array.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }

    fn bytes(&self, ptr: *const sys::mjtByte, len: usize) -> &[sys::mjtByte] {
        if len == 0 || ptr.is_null() {
            return &[];
        }
        // SAFETY: as in f64s, for an mjtByte array.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }
}

/// `<size>` values that set how much memory each [`Data`](crate::Data) holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemorySizes {
    /// Stack size in `mjtNum`s (8 bytes each).
    pub nstack: usize,
    /// Maximum number of scalar constraints.
    pub njmax: usize,
    /// Maximum number of contacts.
    pub nconmax: usize,
}

/// Non-negative MuJoCo count as usize (MuJoCo's sizes are never negative in a compiled model).
pub(crate) fn count(n: c_int) -> usize {
    usize::try_from(n).unwrap_or(0)
}

impl Drop for Model {
    fn drop(&mut self) {
        // SAFETY: self owns the mjModel (from mj_loadXML) and no Data outlives it: every Data
        // holds an Arc<Model>. mj_deleteModel does not call mju_error.
        unsafe { sys::mj_deleteModel(self.raw.as_ptr()) }
    }
}

impl fmt::Debug for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Model")
            .field("nq", &self.nq())
            .field("nv", &self.nv())
            .field("nu", &self.nu())
            .field("nbody", &self.nbody())
            .field("ntendon", &self.ntendon())
            .field("timestep", &self.timestep())
            .field("memory_sizes", &self.memory_sizes())
            .finish_non_exhaustive()
    }
}
