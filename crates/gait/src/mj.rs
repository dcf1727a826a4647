//! MuJoCo 2.2.2 backend of [`crate::physics`], over the `mujoco22` crate.
//!
//! At load time the backend checks the MJCF against what the gait layer assumes, and
//! identifies from MuJoCo itself what the safe binding does not expose:
//! * joints: names, kinds and qpos/dof indices in [`JOINTS`] order;
//! * fixed-tendon coefficients, by perturbing each coordinate and reading tendon lengths;
//! * sagittal inertias, from the mass matrix MuJoCo uses: with the feet off the ground,
//!   `M⁻¹·e_j` is read as the change of `qacc` when a unit force is applied on dof j,
//!   and the inertias are the diagonal remainders once the masses' part
//!   ([`planar::mass_matrix`] with zero inertias) is removed. The whole matrix is then
//!   compared with [`planar::mass_matrix`] entry by entry, which checks the planar tree
//!   (hinge axes, anchors, chains) the contact solve relies on.
//!
//! **The stepped model.** The MJCF's 16 fixed tendons and their actuators are the model's
//! muscle paths (for viewers, and checked against the gait layer at load), but in MuJoCo
//! they cost about a fifth of every step (tendon lengths, transmission, actuator forces)
//! for what the gait layer already has: constant moment arms. So when the model comes from
//! MJCF text, the backend steps a copy compiled without its `<tendon>` and `<actuator>`
//! sections: tendon lengths and velocities are `Σ coef_j·q_j` and `Σ coef_j·q̇_j` with the
//! identified coefficients, and the muscle forces enter through `qfrc_applied` as
//! `−coef_j·F` (MuJoCo's `gear = −1`, `gain = 1` actuator does the same). At load, for a
//! generic state with muscle forces, both models must give the same accelerations and
//! site positions (else a [`GaitError::Model`]). A model given as an already compiled
//! [`Model`] ([`MjPhysics::from_model`]), or whose stripped text does not compile, is
//! stepped as it is, muscle forces through the actuators' `ctrl`.

use std::path::Path;
use std::sync::Arc;

use mujoco22::{Data, JointKind, Mjcf, Model, Warning};

use crate::error::GaitError;
use crate::names::{muscle_name, BODIES, JOINTS, NQ, N_MUSCLES, Q_ROOT_Z};
use crate::paths::SparsePaths;
use crate::physics::{PhysicsModel, PlanarBody, SITES};
use crate::planar::{self, Frames, Inertia, NB};

/// The MuJoCo model and the index maps of the gait layer.
#[derive(Debug)]
pub struct MjPhysics {
    model: Arc<Model>,
    /// The model that is stepped: `model` without tendons and actuators, or `model` itself
    /// when `paths_in_rust` is false (see the module docs).
    stepped: Arc<Model>,
    paths_in_rust: bool,
    origin: String,
    tendon: [usize; N_MUSCLES],
    actuator: [usize; N_MUSCLES],
    body: [usize; NB],
    site: [usize; SITES.len()],
    inertia: Inertia,
    lmtu0: [f64; N_MUSCLES],
    coef: [[f64; NQ]; N_MUSCLES],
    contact_geom: [Option<usize>; 4],
    passive_coupling: [bool; 3],
}

/// The longest timestep, s, a model may be given (`--timestep`): 10 ms, five times the
/// shipped model's; longer steps diverge (issue #26, item 6: `--timestep 1000` "walked" at
/// −3497 m/s).
pub const MAX_TIMESTEP_S: f64 = 0.01;

/// The MJCF numeric that turns on Riener & Edrich (1999)'s passive moments: three flags,
/// hip, knee, ankle (1 = on, 0 = off).
pub const PASSIVE_RE99_NUMERIC: &str = "passive_riener_edrich_1999";

/// Every file the MJCF at `path` loads: the file itself, then each file it includes
/// (followed as [`Mjcf::read`] follows them), so that a run's identity can cover them all
/// (issue #26, item 5). A file that does not parse is only itself (it will not load).
pub fn mjcf_files(path: &Path) -> Vec<std::path::PathBuf> {
    Mjcf::read(path).map_or_else(|_| vec![path.to_owned()], |m| m.files().to_vec())
}

fn model_err(origin: &str, what: impl Into<String>) -> GaitError {
    GaitError::Model {
        path: origin.to_string(),
        what: what.into(),
    }
}

fn phys(e: mujoco22::Error) -> GaitError {
    GaitError::Physics(e.to_string())
}

impl MjPhysics {
    /// Loads and checks an MJCF file (see the module docs). The file and every file it
    /// includes are checked and spliced into one text ([`Mjcf::read`]), each include
    /// resolved against the folder of the file that includes it, and both the model and its
    /// stepped copy are compiled from that text: the result does not depend on the working
    /// directory (issue #26, item 4).
    ///
    /// # Errors
    /// [`GaitError::Model`] if the file does not load or lacks a joint, tendon, actuator,
    /// site, body or `lmtu0_*` numeric the gait layer needs, or its structure differs.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, GaitError> {
        Self::load(path.as_ref(), None)
    }

    /// Loads an MJCF file with its timestep (`opt.timestep` of the compiled model, wherever
    /// the file or its includes set it, or MuJoCo's default) replaced by `timestep_s`, for
    /// timestep studies.
    ///
    /// # Errors
    /// As [`MjPhysics::from_file`], and [`GaitError::Model`] if `timestep_s` is not in
    /// `(0, MAX_TIMESTEP_S]`.
    pub fn from_file_with_timestep(
        path: impl AsRef<Path>,
        timestep_s: f64,
    ) -> Result<Self, GaitError> {
        Self::load(path.as_ref(), Some(timestep_s))
    }

    fn load(path: &Path, timestep_s: Option<f64>) -> Result<Self, GaitError> {
        let origin = path.display().to_string();
        if let Some(dt) = timestep_s {
            if !(dt > 0.0 && dt <= MAX_TIMESTEP_S) {
                return Err(model_err(
                    &origin,
                    format!(
                        "--timestep {dt:e} s is not in (0, {MAX_TIMESTEP_S}] s (a longer step \
                         is not a walking simulation: it diverges)"
                    ),
                ));
            }
        }
        let file = origin.clone();
        let err = |e: mujoco22::Error| model_err(&file, e.to_string());
        // a file that is not text is left to MuJoCo's own message
        if std::fs::read_to_string(path).is_err() {
            let model = Model::from_xml_file(path).map_err(err)?;
            return Self::from_model(Arc::new(model), origin);
        }
        let mjcf = Mjcf::read(path).map_err(err)?;
        let mut model = Model::from_mjcf(&mjcf).map_err(err)?;
        let origin = match timestep_s {
            Some(dt) => {
                model.set_timestep(dt).map_err(err)?;
                format!("{origin} (timestep {dt} s)")
            }
            None => origin,
        };
        let mut me = Self::from_model(Arc::new(model), origin)?;
        let stripped = strip_sections(mjcf.text(), &["tendon", "actuator"])
            .and_then(|t| Model::from_mjcf(&mjcf.with_text(t)).ok())
            .filter(|m| m.nu() == 0 && m.ntendon() == 0);
        if let Some(mut m) = stripped {
            if let Some(dt) = timestep_s {
                m.set_timestep(dt).map_err(err)?;
            }
            me.stepped = Arc::new(m);
            me.paths_in_rust = true;
            me.check_stepped_model()?;
        }
        Ok(me)
    }

    /// Checks an already loaded model (see the module docs).
    ///
    /// # Errors
    /// As [`MjPhysics::from_file`].
    pub fn from_model(model: Arc<Model>, origin: String) -> Result<Self, GaitError> {
        let m = &model;
        if m.nq() != NQ || m.nv() != NQ {
            return Err(model_err(
                &origin,
                format!("expected nq = nv = 9, got {} and {}", m.nq(), m.nv()),
            ));
        }
        for (k, name) in JOINTS.iter().enumerate() {
            let id = m
                .joint_id(name)
                .map_err(|e| model_err(&origin, e.to_string()))?;
            let kind = m.joint_kind(id).map_err(phys)?;
            let want = if k < 2 {
                JointKind::Slide
            } else {
                JointKind::Hinge
            };
            if kind != want {
                return Err(model_err(
                    &origin,
                    format!("joint {name} must be {want:?}, is {kind:?}"),
                ));
            }
            if m.joint_qpos_index(id).map_err(phys)? != k
                || m.joint_dof_index(id).map_err(phys)? != k
            {
                return Err(model_err(
                    &origin,
                    format!("joint {name} must be coordinate {k}"),
                ));
            }
        }
        let mut tendon = [0; N_MUSCLES];
        let mut actuator = [0; N_MUSCLES];
        let mut lmtu0 = [0.0; N_MUSCLES];
        for i in 0..N_MUSCLES {
            let n = muscle_name(i);
            tendon[i] = m
                .tendon_id(&n)
                .map_err(|e| model_err(&origin, e.to_string()))?;
            actuator[i] = m
                .actuator_id(&n)
                .map_err(|e| model_err(&origin, e.to_string()))?;
            let key = format!("lmtu0_{n}");
            let v = m
                .numeric(&key)
                .map_err(|e| model_err(&origin, e.to_string()))?;
            if v.len() != 1 || !(v[0] > 0.0 && v[0].is_finite()) {
                return Err(model_err(
                    &origin,
                    format!("numeric {key} must hold one positive length"),
                ));
            }
            lmtu0[i] = v[0];
        }
        let passive_coupling = match m.numeric(PASSIVE_RE99_NUMERIC) {
            Err(_) => [false; 3],
            Ok(v) => {
                let flags: Vec<bool> = v
                    .iter()
                    .filter_map(|&x| (x == 0.0 || x == 1.0).then_some(x == 1.0))
                    .collect();
                if v.len() != 3 || flags.len() != 3 {
                    return Err(model_err(
                        &origin,
                        format!(
                            "numeric {PASSIVE_RE99_NUMERIC} must hold three flags (hip knee \
                             ankle, each 0 or 1), not {v:?}"
                        ),
                    ));
                }
                [flags[0], flags[1], flags[2]]
            }
        };
        let mut body = [0; NB];
        for (b, name) in BODIES.iter().enumerate() {
            body[b] = m
                .body_id(name)
                .map_err(|e| model_err(&origin, e.to_string()))?;
        }
        let mut site = [0; SITES.len()];
        for (s, name) in SITES.iter().enumerate() {
            site[s] = m
                .site_id(name)
                .map_err(|e| model_err(&origin, e.to_string()))?;
        }
        let mut inertia = Inertia::default();
        for b in 0..NB {
            inertia.mass[b] = m.body_mass()[body[b]];
        }
        let mut contact_geom = [None; 4];
        for (k, g) in contact_geom.iter_mut().enumerate() {
            *g = m.geom_id(SITES[k]).ok();
        }
        let mut me = MjPhysics {
            stepped: Arc::clone(&model),
            paths_in_rust: false,
            model,
            origin,
            tendon,
            actuator,
            body,
            site,
            inertia,
            lmtu0,
            coef: [[0.0; NQ]; N_MUSCLES],
            contact_geom,
            passive_coupling,
        };
        me.identify()?;
        Ok(me)
    }

    /// The MuJoCo model of the MJCF (with its tendons and actuators).
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The model that is stepped: [`MjPhysics::model`] without tendons and actuators when
    /// the muscle paths are applied from Rust, else the same model (see the module docs).
    pub fn stepped_model(&self) -> &Arc<Model> {
        &self.stepped
    }

    /// Whether the muscle paths are computed and applied in Rust (the stepped model has no
    /// tendons and actuators).
    pub fn paths_in_rust(&self) -> bool {
        self.paths_in_rust
    }

    /// For a generic state with generic muscle forces and applied forces, the MJCF model
    /// (forces as actuator `ctrl`) and the stepped model (forces as `−coef·F` in
    /// `qfrc_applied`) must agree on accelerations and site positions, and the stepped
    /// body's tendon lengths and velocities on MuJoCo's.
    fn check_stepped_model(&self) -> Result<(), GaitError> {
        let mut q = [0.0; NQ];
        let pose = [0.3, 0.95, 0.1, -0.3, 0.2, 0.5, -0.7, 0.15, -0.2];
        q.copy_from_slice(&pose);
        let v = [0.8, -0.1, 0.3, -1.2, 2.0, 0.7, 1.5, -0.4, 0.9];
        let g = [5.0, -3.0, 2.0, 1.0, -4.0, 0.5, 0.25, 3.0, -1.5];
        let force: [f64; N_MUSCLES] = std::array::from_fn(|i| 150.0 + 37.0 * i as f64);
        let mut full = Data::new(&self.model).map_err(phys)?;
        full.qpos_mut().copy_from_slice(&q);
        full.qvel_mut().copy_from_slice(&v);
        full.qfrc_applied_mut().copy_from_slice(&g);
        for i in 0..N_MUSCLES {
            full.ctrl_mut()[self.actuator[i]] = force[i];
        }
        full.forward().map_err(phys)?;
        let mut body = self.new_body()?;
        body.set_state(0.0, &q, &v)?;
        body.applied_mut().copy_from_slice(&g);
        for i in 0..N_MUSCLES {
            body.set_muscle_force(i, force[i]);
            let (lm, vm) = (
                full.ten_length()[self.tendon[i]],
                full.ten_velocity()[self.tendon[i]],
            );
            let (lr, vr) = (body.tendon_length(i), body.tendon_velocity(i));
            if (lm - lr).abs() > 1e-12 || (vm - vr).abs() > 1e-12 {
                return Err(model_err(
                    &self.origin,
                    format!(
                        "tendon {} has length {lm} m, velocity {vm} m/s in MuJoCo but {lr}, {vr} from its coefficients",
                        muscle_name(i)
                    ),
                ));
            }
        }
        let total = body.total_applied();
        body.data.qfrc_applied_mut().copy_from_slice(&total);
        body.data.forward().map_err(phys)?;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs());
        for j in 0..NQ {
            let (a, b) = (full.qacc()[j], body.data.qacc()[j]);
            if !close(a, b) {
                return Err(model_err(
                    &self.origin,
                    format!("with muscle forces as actuator controls the acceleration of dof {j} is {a}, with them applied along the identified paths {b}: the actuators must be gear -1, gain 1 on the muscle tendons"),
                ));
            }
        }
        for s in 0..SITES.len() {
            let (a, b) = (full.site_xpos()[self.site[s]], body.site(s));
            if !close(a[0], b[0]) || !close(a[2], b[1]) {
                return Err(model_err(
                    &self.origin,
                    format!(
                        "site {} differs between the MJCF model and its copy without tendons",
                        SITES[s]
                    ),
                ));
            }
        }
        Ok(())
    }

    fn identify(&mut self) -> Result<(), GaitError> {
        let mut d = Data::new(&self.model).map_err(phys)?;
        // feet well off the ground, a generic pose so no entry vanishes by symmetry
        let mut q = [0.0; NQ];
        q[Q_ROOT_Z] = 3.0;
        let pose = [0.1, -0.3, 0.2, 0.5, -0.7, 0.15, -0.2, -0.4, 0.25];
        q[2..].copy_from_slice(&pose[2..]);
        let set = |d: &mut Data, q: &[f64; NQ], f: &[f64; NQ]| -> Result<(), GaitError> {
            d.qpos_mut().copy_from_slice(q);
            d.qvel_mut().fill(0.0);
            d.ctrl_mut().fill(0.0);
            d.qfrc_applied_mut().copy_from_slice(f);
            d.forward().map_err(phys)
        };
        // tendon coefficients by central differences (tendons are linear in q: exact)
        for j in 0..NQ {
            let h = 1e-3;
            let mut qp = q;
            qp[j] += h;
            set(&mut d, &qp, &[0.0; NQ])?;
            let lp: Vec<f64> = self.tendon.iter().map(|&t| d.ten_length()[t]).collect();
            let mut qm = q;
            qm[j] -= h;
            set(&mut d, &qm, &[0.0; NQ])?;
            for i in 0..N_MUSCLES {
                let c = (lp[i] - d.ten_length()[self.tendon[i]]) / (2.0 * h);
                self.coef[i][j] = if c.abs() < 1e-12 { 0.0 } else { c };
            }
        }
        // inverse mass matrix columns
        set(&mut d, &q, &[0.0; NQ])?;
        let a0: Vec<f64> = d.qacc().to_vec();
        let frames = frames_of(&d, &self.body);
        let mut minv = [0.0; NQ * NQ];
        for j in 0..NQ {
            let mut f = [0.0; NQ];
            f[j] = 1.0;
            set(&mut d, &q, &f)?;
            for i in 0..NQ {
                minv[i * NQ + j] = d.qacc()[i] - a0[i];
            }
        }
        let l = planar::cholesky(&minv)
            .ok_or_else(|| model_err(&self.origin, "inverse mass matrix not positive definite"))?;
        // M = (M⁻¹)⁻¹ column by column
        let mut m_mj = [0.0; NQ * NQ];
        for j in 0..NQ {
            let mut e = [0.0; NQ];
            e[j] = 1.0;
            planar::solve_m(&l, &mut e);
            for i in 0..NQ {
                m_mj[i * NQ + j] = e[i];
            }
        }
        let m0 = planar::mass_matrix(
            &frames,
            &Inertia {
                mass: self.inertia.mass,
                iy: [0.0; NB],
            },
        );
        // diagonal remainders: hinge j carries the inertias of its subtree
        let mut sub = [0.0; NQ];
        for j in 2..NQ {
            sub[j] = m_mj[j * NQ + j] - m0[j * NQ + j];
        }
        // foot, shank, thigh of each leg from the distal end; trunk from the trunk hinge
        self.inertia.iy[3] = sub[5];
        self.inertia.iy[2] = sub[4] - sub[5];
        self.inertia.iy[1] = sub[3] - sub[4];
        self.inertia.iy[6] = sub[8];
        self.inertia.iy[5] = sub[7] - sub[8];
        self.inertia.iy[4] = sub[6] - sub[7];
        self.inertia.iy[0] = sub[2] - sub[3] - sub[6];
        let m_planar = planar::mass_matrix(&frames, &self.inertia);
        for i in 0..NQ {
            for j in 0..NQ {
                let (a, b) = (m_mj[i * NQ + j], m_planar[i * NQ + j]);
                if (a - b).abs() > 1e-6 * (1.0 + a.abs()) {
                    return Err(model_err(
                        &self.origin,
                        format!("mass matrix entry ({i},{j}) is {a} in MuJoCo but {b} for the planar tree: the model is not the planar gait2d tree"),
                    ));
                }
            }
        }
        if self.inertia.iy.iter().any(|&v| v.is_nan() || v <= 0.0) {
            return Err(model_err(
                &self.origin,
                format!("identified inertias not positive: {:?}", self.inertia.iy),
            ));
        }
        Ok(())
    }
}

fn frames_of(d: &Data, body: &[usize; NB]) -> Frames {
    let (xpos, xipos) = (d.xpos(), d.xipos());
    let mut fr = Frames::default();
    for b in 0..NB {
        let (p, c) = (xpos[body[b]], xipos[body[b]]);
        fr.origin[b] = [p[0], p[2]];
        fr.com[b] = [c[0], c[2]];
    }
    fr
}

impl PhysicsModel for MjPhysics {
    type Body = MjBody;

    fn has_engine_foot_contacts(&self) -> bool {
        self.contact_geom.iter().any(Option::is_some)
    }
    fn new_body(&self) -> Result<MjBody, GaitError> {
        let paths = self
            .paths_in_rust
            .then(|| SparsePaths::from_dense(&self.coef));
        Ok(MjBody {
            data: Data::new(&self.stepped).map_err(phys)?,
            tendon: self.tendon,
            actuator: self.actuator,
            body: self.body,
            site: self.site,
            contact_geom: self.contact_geom,
            paths,
            force: [0.0; N_MUSCLES],
            applied: [0.0; NQ],
        })
    }
    fn timestep(&self) -> f64 {
        self.model.timestep()
    }
    fn inertia(&self) -> &Inertia {
        &self.inertia
    }
    fn lmtu0(&self) -> &[f64; N_MUSCLES] {
        &self.lmtu0
    }
    fn passive_coupling(&self) -> [bool; 3] {
        self.passive_coupling
    }
    fn tendon_coef(&self) -> &[[f64; NQ]; N_MUSCLES] {
        &self.coef
    }
    fn origin(&self) -> &str {
        &self.origin
    }
}

/// One simulation's MuJoCo Data (of the stepped model, see the module docs) with the
/// gait layer's index maps.
#[derive(Debug)]
pub struct MjBody {
    data: Data,
    tendon: [usize; N_MUSCLES],
    actuator: [usize; N_MUSCLES],
    body: [usize; NB],
    site: [usize; SITES.len()],
    contact_geom: [Option<usize>; 4],
    /// The muscle paths when they are applied from Rust; `None`: through the actuators.
    paths: Option<SparsePaths>,
    /// Muscle forces for the coming step2, N.
    force: [f64; N_MUSCLES],
    /// Applied generalised forces for the coming step2 (without the muscles').
    applied: [f64; NQ],
}

impl MjBody {
    /// The MuJoCo Data (read-only) of the stepped model: without tendons and actuators when
    /// the paths are applied from Rust ([`MjPhysics::paths_in_rust`]); `qfrc_applied` then
    /// includes the muscles' generalised forces of the last step2.
    pub fn data(&self) -> &Data {
        &self.data
    }

    /// The generalised forces step2 applies: `applied` plus, with the paths in Rust, the
    /// muscles' `−coef·F`.
    fn total_applied(&self) -> [f64; NQ] {
        let mut f = self.applied;
        if let Some(p) = &self.paths {
            for i in 0..N_MUSCLES {
                p.sub_force(i, self.force[i], &mut f);
            }
        }
        f
    }

    fn check(&mut self) -> Result<(), GaitError> {
        if self.data.has_warnings() {
            for w in [
                Warning::BadQpos,
                Warning::BadQvel,
                Warning::BadQacc,
                Warning::BadCtrl,
                Warning::Inertia,
            ] {
                if self.data.warning(w).count > 0 {
                    let msg = self.data.last_warning_message().unwrap_or("").to_string();
                    return Err(GaitError::Physics(format!(
                        "MuJoCo warning {w:?} at t = {:.4} s: {msg}",
                        self.data.time()
                    )));
                }
            }
        }
        Ok(())
    }
}

impl PlanarBody for MjBody {
    fn time(&self) -> f64 {
        self.data.time()
    }
    fn qpos(&self) -> &[f64] {
        self.data.qpos()
    }
    fn qvel(&self) -> &[f64] {
        self.data.qvel()
    }
    fn set_state(
        &mut self,
        time: f64,
        qpos: &[f64; NQ],
        qvel: &[f64; NQ],
    ) -> Result<(), GaitError> {
        self.data.reset().map_err(phys)?;
        self.force = [0.0; N_MUSCLES];
        self.applied = [0.0; NQ];
        self.data.set_time(time);
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.qvel_mut().copy_from_slice(qvel);
        self.data.forward().map_err(phys)?;
        self.check()
    }
    fn step1(&mut self) -> Result<(), GaitError> {
        self.data.step1().map_err(phys)?;
        self.check()
    }
    fn step2(&mut self) -> Result<(), GaitError> {
        let f = self.total_applied();
        self.data.qfrc_applied_mut().copy_from_slice(&f);
        self.data.step2().map_err(phys)?;
        self.check()
    }
    #[inline]
    fn tendon_length(&self, i: usize) -> f64 {
        match &self.paths {
            Some(p) => p.dot(i, self.data.qpos()),
            None => self.data.ten_length()[self.tendon[i]],
        }
    }
    #[inline]
    fn tendon_velocity(&self, i: usize) -> f64 {
        match &self.paths {
            Some(p) => p.dot(i, self.data.qvel()),
            None => self.data.ten_velocity()[self.tendon[i]],
        }
    }
    fn tendon_lengths_velocities(
        &self,
        length: &mut [f64; N_MUSCLES],
        velocity: &mut [f64; N_MUSCLES],
    ) {
        match &self.paths {
            Some(p) => {
                let (q, v) = (self.data.qpos(), self.data.qvel());
                for i in 0..N_MUSCLES {
                    length[i] = p.dot(i, q);
                    velocity[i] = p.dot(i, v);
                }
            }
            None => {
                let (l, v) = (self.data.ten_length(), self.data.ten_velocity());
                for i in 0..N_MUSCLES {
                    length[i] = l[self.tendon[i]];
                    velocity[i] = v[self.tendon[i]];
                }
            }
        }
    }
    fn predicted_tendon_lengths(&self, h: f64, out: &mut [f64; N_MUSCLES]) {
        match &self.paths {
            Some(p) => {
                // constant moment arms: ℓ + h·ℓ̇ = Σ coef·(q + h·q̇), one sum per muscle
                let (q, v) = (&self.data.qpos()[..NQ], &self.data.qvel()[..NQ]);
                let mut w = [0.0; NQ];
                for j in 0..NQ {
                    w[j] = q[j] + h * v[j];
                }
                p.dot_all(&w, out);
            }
            None => {
                let (l, v) = (self.data.ten_length(), self.data.ten_velocity());
                for i in 0..N_MUSCLES {
                    out[i] = l[self.tendon[i]] + h * v[self.tendon[i]];
                }
            }
        }
    }
    #[inline]
    fn set_muscle_force(&mut self, i: usize, force_n: f64) {
        self.force[i] = force_n;
        if self.paths.is_none() {
            let a = self.actuator[i];
            self.data.ctrl_mut()[a] = force_n;
        }
    }
    fn applied_mut(&mut self) -> &mut [f64] {
        &mut self.applied
    }
    fn bias(&self) -> &[f64] {
        self.data.qfrc_bias()
    }
    fn frames(&self) -> Frames {
        frames_of(&self.data, &self.body)
    }
    #[inline]
    fn site(&self, s: usize) -> [f64; 2] {
        let p = self.data.site_xpos()[self.site[s]];
        [p[0], p[2]]
    }
    fn engine_contact_forces(&self) -> [[f64; 2]; 4] {
        let mut out = [[0.0; 2]; 4];
        if self.contact_geom.iter().all(Option::is_none) {
            return out;
        }
        for (n, c) in self.data.contacts().enumerate() {
            if !c.active {
                continue;
            }
            for k in 0..4 {
                let Some(g) = self.contact_geom[k] else {
                    continue;
                };
                let sign = if c.geom2 == g {
                    1.0
                } else if c.geom1 == g {
                    -1.0
                } else {
                    continue;
                };
                if let Ok(f) = self.data.contact_force(n) {
                    let w = c.frame_to_world([f[0], f[1], f[2]]);
                    out[k][0] += sign * w[0];
                    out[k][1] += sign * w[2];
                }
            }
        }
        out
    }
}

/// `xml` with every `<tag …>…</tag>` (or `<tag …/>`) element of the given names removed,
/// comments left alone; `None` if there is none or the text ends inside one.
fn strip_sections(xml: &str, tags: &[&str]) -> Option<String> {
    let b = xml.as_bytes();
    let find = |from: usize, pat: &[u8]| -> Option<usize> {
        b.get(from..)?
            .windows(pat.len())
            .position(|w| w == pat)
            .map(|p| p + from)
    };
    let mut out = String::with_capacity(xml.len());
    let (mut i, mut kept_from, mut removed) = (0, 0, 0);
    while i < b.len() {
        if b[i..].starts_with(b"<!--") {
            i = find(i + 4, b"-->")? + 3;
            continue;
        }
        if b[i] == b'<' {
            let tag = tags.iter().find(|t| {
                b[i + 1..].starts_with(t.as_bytes())
                    && matches!(
                        b.get(i + 1 + t.len()),
                        Some(b' ' | b'\t' | b'\n' | b'\r' | b'>' | b'/')
                    )
            });
            if let Some(tag) = tag {
                let gt = find(i, b">")?;
                let end = if b[gt - 1] == b'/' {
                    gt + 1
                } else {
                    // the closing tag, skipping comments inside
                    let close = format!("</{tag}>");
                    let mut k = gt + 1;
                    loop {
                        let c = find(k, close.as_bytes())?;
                        match find(k, b"<!--") {
                            Some(cm) if cm < c => k = find(cm + 4, b"-->")? + 3,
                            _ => break c + close.len(),
                        }
                    }
                };
                out.push_str(&xml[kept_from..i]);
                kept_from = end;
                i = end;
                removed += 1;
                continue;
            }
        }
        i += 1;
    }
    out.push_str(&xml[kept_from..]);
    (removed > 0).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strip_sections_removes_elements_not_comments() {
        let xml = "<m><!-- <tendon> in a comment --><tendon><fixed name=\"a\"/><!-- </tendon> --></tendon>\
                   <tendonx/><default><tendon width=\"1\"/></default><actuator>\n<general/></actuator><b/></m>";
        let s = strip_sections(xml, &["tendon", "actuator"]).unwrap();
        assert_eq!(
            s,
            "<m><!-- <tendon> in a comment --><tendonx/><default></default><b/></m>"
        );
        assert!(strip_sections("<m><b/></m>", &["tendon"]).is_none());
        assert!(strip_sections("<m><tendon><fixed/></m>", &["tendon"]).is_none());
    }

    #[test]
    fn shipped_models_step_without_tendons() {
        for path in [crate::DEFAULT_MODEL_PATH, crate::MJCONTACT_MODEL_PATH] {
            let p = MjPhysics::from_file(path).unwrap();
            assert!(p.paths_in_rust(), "{path}");
            assert_eq!(p.stepped_model().ntendon(), 0);
            assert_eq!(p.stepped_model().nu(), 0);
            assert_eq!(p.model().ntendon(), N_MUSCLES);
            assert_eq!(p.model().nu(), N_MUSCLES);
        }
        // an already compiled model is stepped as it is
        let m = Arc::new(Model::from_xml_file(crate::DEFAULT_MODEL_PATH).unwrap());
        let p = MjPhysics::from_model(m, "compiled".into()).unwrap();
        assert!(!p.paths_in_rust());
        assert_eq!(p.stepped_model().nu(), N_MUSCLES);
    }
}
