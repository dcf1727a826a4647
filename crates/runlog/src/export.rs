//! Exports of a run log's joint states: CSV, and an OpenSim motion file (`.mot`).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::error::ExportError;
use crate::reader::RunLog;
use crate::records::JointState;

/// Creates the file at `path` through `write` without ever leaving it half written: the
/// output goes to a sibling `.partial` file that is renamed onto `path` only when `write`
/// succeeds, and removed when it fails, so an earlier file at `path` stays whole. For
/// example `write_to_file(path, &[&log.path], |w| write_joint_csv(&log, w))`. `path` must
/// not be one of `inputs`, nor a device or other non-regular file
/// ([`crate::check_output`]).
///
/// # Errors
/// [`ExportError::Output`] if `path` is refused, [`ExportError::File`] if the file cannot
/// be created, written or renamed, or the error `write` returns.
pub fn write_to_file(
    path: impl AsRef<Path>,
    inputs: &[&Path],
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), ExportError>,
) -> Result<(), ExportError> {
    let path = path.as_ref();
    crate::output::check_output(path, inputs)?;
    let path = &crate::output::rename_target(path);
    let partial = crate::writer::partial_path(path);
    let file_err = |action: &'static str, p: &Path| {
        let p = p.to_owned();
        move |source| ExportError::File {
            action,
            path: p,
            source,
        }
    };
    let file = File::create(&partial).map_err(file_err("cannot create", &partial))?;
    let mut out = BufWriter::new(file);
    let result = write(&mut out).and_then(|()| {
        let file = out
            .into_inner()
            .map_err(|e| e.into_error())
            .map_err(file_err("cannot write", &partial))?;
        file.sync_all().map_err(file_err("cannot sync", &partial))
    });
    let result = result.and_then(|()| Ok(crate::output::check_regular(path)?));
    match result {
        Ok(()) => std::fs::rename(&partial, path).map_err(file_err("cannot rename onto", path)),
        Err(e) => {
            let _ = std::fs::remove_file(&partial);
            Err(e)
        }
    }
}

/// Writes `/joint_state` as CSV: a header row `t,qpos:NAME...,qvel:NAME...`, then one row
/// per message with SI values (s, rad or m, rad/s or m/s) in the shortest form that reads
/// back to the same `f64` (NaN and infinities as `NaN`, `inf`, `-inf`). Names with a comma,
/// quote or line break are quoted as RFC 4180 says.
///
/// # Errors
/// [`ExportError::NoJointStates`], [`ExportError::InconsistentNames`] when the joint names
/// change between messages, [`ExportError::Io`].
pub fn write_joint_csv<W: Write>(log: &RunLog, mut out: W) -> Result<(), ExportError> {
    let names = consistent_names(&log.joint_states)?;
    let mut header = vec!["t".to_owned()];
    header.extend(names.iter().map(|n| csv_field(&format!("qpos:{n}"))));
    header.extend(names.iter().map(|n| csv_field(&format!("qvel:{n}"))));
    writeln!(out, "{}", header.join(","))?;
    for s in &log.joint_states {
        write!(out, "{:?}", s.t)?;
        for x in s.qpos.iter().chain(&s.qvel) {
            write!(out, ",{x:?}")?;
        }
        writeln!(out)?;
    }
    out.flush()?;
    Ok(())
}

/// One column of a `.mot` file: which logged joint it shows, under which OpenSim
/// coordinate name, and how to convert it.
#[derive(Debug, Clone, PartialEq)]
pub struct MotColumn {
    /// Joint name in `/joint_state`.
    pub joint: String,
    /// Column name in the `.mot` file (the OpenSim coordinate, e.g. `hip_flexion_r`).
    pub name: String,
    /// An angle (written in degrees) rather than a translation (written in metres).
    pub is_angle: bool,
    /// Factor applied to the logged value before the unit conversion (e.g. −1 where the
    /// OpenSim model counts the angle the other way). Default 1.
    pub scale: f64,
}

impl MotColumn {
    /// Angle column `name` from joint `joint` (rad in the log, degrees in the file).
    pub fn angle(joint: &str, name: &str) -> Self {
        MotColumn {
            joint: joint.to_owned(),
            name: name.to_owned(),
            is_angle: true,
            scale: 1.0,
        }
    }

    /// Translation column `name` from joint `joint` (m in the log and the file).
    pub fn translation(joint: &str, name: &str) -> Self {
        MotColumn {
            is_angle: false,
            ..Self::angle(joint, name)
        }
    }

    /// The same column with the logged value multiplied by `scale` first.
    #[must_use]
    pub fn scaled(self, scale: f64) -> Self {
        MotColumn { scale, ..self }
    }
}

/// Writes the joint positions as an OpenSim Storage motion file, which OpenSim opens as a
/// motion of a model with these coordinates:
///
/// ```text
/// NAME
/// version=1
/// nRows=N
/// nColumns=1+COLUMNS
/// inDegrees=yes
/// endheader
/// time<TAB>COLUMN...
/// ```
///
/// then one tab-separated row per `/joint_state` message. Which joints map to which OpenSim
/// coordinates is the caller's choice (`columns`).
///
/// # Errors
/// [`ExportError::NoJointStates`], [`ExportError::InconsistentNames`],
/// [`ExportError::UnknownJoint`] for a column whose joint is not logged,
/// [`ExportError::BadColumnName`] for a name with a tab or line break,
/// [`ExportError::NonFinite`] (OpenSim needs numbers), [`ExportError::Io`].
pub fn write_mot<W: Write>(
    log: &RunLog,
    title: &str,
    columns: &[MotColumn],
    mut out: W,
) -> Result<(), ExportError> {
    let names = consistent_names(&log.joint_states)?;
    for name in std::iter::once(title).chain(columns.iter().map(|c| c.name.as_str())) {
        if name.contains(['\t', '\n', '\r']) {
            return Err(ExportError::BadColumnName {
                name: name.to_owned(),
            });
        }
    }
    let index: Vec<usize> = columns
        .iter()
        .map(|c| {
            names
                .iter()
                .position(|n| *n == c.joint)
                .ok_or_else(|| ExportError::UnknownJoint {
                    joint: c.joint.clone(),
                    available: names.join(", "),
                })
        })
        .collect::<Result<_, _>>()?;
    // Check every value before writing anything, so a failed export leaves no half file.
    for s in &log.joint_states {
        for (c, &i) in columns.iter().zip(&index) {
            if !mot_value(c, s.qpos[i]).is_finite() || !s.t.is_finite() {
                return Err(ExportError::NonFinite {
                    joint: c.joint.clone(),
                    t: s.t,
                });
            }
        }
    }
    writeln!(out, "{title}")?;
    writeln!(out, "version=1")?;
    writeln!(out, "nRows={}", log.joint_states.len())?;
    writeln!(out, "nColumns={}", columns.len() + 1)?;
    writeln!(out, "inDegrees=yes")?;
    writeln!(out, "endheader")?;
    write!(out, "time")?;
    for c in columns {
        write!(out, "\t{}", c.name)?;
    }
    writeln!(out)?;
    for s in &log.joint_states {
        write!(out, "{:?}", s.t)?;
        for (c, &i) in columns.iter().zip(&index) {
            write!(out, "\t{:?}", mot_value(c, s.qpos[i]))?;
        }
        writeln!(out)?;
    }
    out.flush()?;
    Ok(())
}

/// The value written for a logged joint position: scaled, and in degrees for angles.
fn mot_value(c: &MotColumn, q: f64) -> f64 {
    let v = c.scale * q;
    if c.is_angle {
        v.to_degrees()
    } else {
        v
    }
}

/// The joint names, the same in every message.
fn consistent_names(states: &[JointState]) -> Result<&[String], ExportError> {
    let first = states.first().ok_or(ExportError::NoJointStates)?;
    for (row, s) in states.iter().enumerate() {
        if s.names != first.names {
            return Err(ExportError::InconsistentNames { row });
        }
    }
    Ok(&first.names)
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}
