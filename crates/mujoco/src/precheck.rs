//! Numbers MuJoCo 2.2 cannot survive, refused before `mj_loadXML` sees the MJCF (issue
//! #17, item 3): nan/inf or astronomically large values in a site or geom position hang
//! `mj_loadXML` (inside `mj_setLengthRange`), and a timestep that is not > 0 makes every
//! fixed-duration run step forever.
//!
//! This is a scan of the attribute values, not an XML parser: comments are skipped,
//! attributes that hold names or keywords are ignored, and every number of the others must
//! be finite; positions and sizes must lie within ±[`MAX_LENGTH_M`], other numbers within
//! ±[`MAX_NUMBER`]. Files pulled in by `<include>` are not scanned.

/// The largest coordinate or size, m, accepted in an MJCF (a model 10 km across).
pub const MAX_LENGTH_M: f64 = 1e4;
/// The largest magnitude of any other number accepted.
pub const MAX_NUMBER: f64 = 1e12;

/// Attributes that hold lengths or positions.
const LENGTHS: &[&str] = &[
    "pos",
    "size",
    "fromto",
    "radius",
    "margin",
    "gap",
    "width",
    "springlength",
    "lengthrange",
    "fitscale",
    "scale",
    "extent",
    "zaxis",
    "axis",
    "xyaxes",
    "quat",
    "axisangle",
    "euler",
];

/// Attributes whose values are names, paths or keywords (never scanned as numbers).
const TEXT: &[&str] = &[
    "name",
    "class",
    "childclass",
    "file",
    "model",
    "type",
    "mode",
    "joint",
    "joint1",
    "joint2",
    "jointinparent",
    "site",
    "body",
    "body1",
    "body2",
    "geom",
    "geom1",
    "geom2",
    "tendon",
    "tendon1",
    "tendon2",
    "actuator",
    "mesh",
    "material",
    "texture",
    "hfield",
    "target",
    "objtype",
    "objname",
    "refname",
    "prefix",
    "content_type",
    "builtin",
    "mark",
    "meshdir",
    "texturedir",
    "assetdir",
    "coordinate",
    "angle",
    "inertiafromgeom",
    "integrator",
    "collision",
    "cone",
    "jacobian",
    "solver",
    "eulerseq",
    "dyntype",
    "gaintype",
    "biastype",
    "limited",
    "ctrllimited",
    "forcelimited",
    "actlimited",
    "data",
    "user",
    "key",
    "slidersite",
    "cranksite",
    "fileright",
    "fileleft",
    "fileup",
    "filedown",
    "filefront",
    "fileback",
    "gridlayout",
    "bodyname",
];

/// The first number of `xml` that MuJoCo cannot survive, described (attribute, element,
/// line, why), or `None` if there is none.
pub fn refuse(xml: &str) -> Option<String> {
    let bytes = xml.as_bytes();
    let mut i = 0;
    let mut element = "";
    while i < bytes.len() {
        if xml[i..].starts_with("<!--") {
            i = xml[i..].find("-->").map_or(bytes.len(), |e| i + e + 3);
            continue;
        }
        match bytes[i] {
            b'<' => {
                let start = i + 1;
                let end = xml[start..]
                    .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
                    .map_or(bytes.len(), |e| start + e);
                element = &xml[start..end];
                i = end;
            }
            b'"' | b'\'' => {
                // an attribute value: its name is the word before `=`
                let quote = bytes[i];
                let vstart = i + 1;
                let vend = xml[vstart..]
                    .find(quote as char)
                    .map_or(bytes.len(), |e| vstart + e);
                let before = xml[..i].trim_end();
                if let Some(before) = before.strip_suffix('=') {
                    let before = before.trim_end();
                    let name_start = before
                        .rfind(|c: char| c.is_whitespace() || c == '<')
                        .map_or(0, |p| p + 1);
                    let attr = &before[name_start..];
                    if let Some(why) = check(attr, &xml[vstart..vend]) {
                        let line = xml[..i].matches('\n').count() + 1;
                        return Some(format!(
                            "line {line}: <{element} {attr}=\"{}\">: {why} (refused before \
                             MuJoCo 2.2, which hangs or steps forever on such values)",
                            short(&xml[vstart..vend])
                        ));
                    }
                }
                i = vend + 1;
            }
            _ => i += 1,
        }
    }
    None
}

fn short(v: &str) -> String {
    if v.chars().count() > 60 {
        format!("{}…", v.chars().take(60).collect::<String>())
    } else {
        v.to_string()
    }
}

/// Why the value of `attr` is refused, if it is.
fn check(attr: &str, value: &str) -> Option<String> {
    let attr_lc = attr.to_ascii_lowercase();
    if TEXT.contains(&attr_lc.as_str()) {
        return None;
    }
    let tokens: Vec<&str> = value.split_whitespace().collect();
    let numbers: Vec<f64> = tokens.iter().filter_map(|t| number(t)).collect();
    // not a numeric attribute (e.g. a keyword such as "true" or "auto")
    if numbers.len() != tokens.len() || numbers.is_empty() {
        return None;
    }
    if let Some(x) = numbers.iter().find(|x| !x.is_finite()) {
        return Some(format!("{x} is not a finite number"));
    }
    if attr_lc == "timestep" && numbers.iter().any(|&x| x <= 0.0) {
        return Some("the timestep must be > 0 s".into());
    }
    let (limit, what) = if LENGTHS.contains(&attr_lc.as_str()) {
        (MAX_LENGTH_M, "a position or size")
    } else {
        (MAX_NUMBER, "a number")
    };
    numbers
        .iter()
        .find(|x| x.abs() > limit)
        .map(|x| format!("{x:e} is too large for {what} (at most ±{limit:e})"))
}

/// A number as MuJoCo's `strtod` would read it, including nan/inf spellings.
fn number(t: &str) -> Option<f64> {
    if let Ok(x) = t.parse::<f64>() {
        return Some(x);
    }
    let lc = t.to_ascii_lowercase();
    let body = lc.trim_start_matches(['+', '-']);
    if body.starts_with("nan") {
        Some(f64::NAN)
    } else if body.starts_with("inf") {
        Some(if lc.starts_with('-') {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        })
    } else {
        // anything else (hexadecimal included) is left to MuJoCo
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keywords_and_names() {
        assert!(refuse(r#"<geom name="inf" type="sphere" size="0.1"/>"#).is_none());
        assert!(refuse(r#"<compiler angle="radian" inertiafromgeom="true"/>"#).is_none());
        assert!(refuse(r#"<geom pos="0 0 nan(1)"/>"#).is_some());
        assert!(refuse(r#"<geom pos='0 0 -inf'/>"#).is_some());
        assert!(refuse(r#"<geom pos="0 0 2e4"/>"#).is_some());
        assert!(refuse(r#"<motor gear="1e13"/>"#).is_some());
        assert!(refuse(r#"<motor gear="1e11"/>"#).is_none());
        assert!(refuse(r#"<!-- <geom pos="nan"/> --><geom pos="1 2 3"/>"#).is_none());
        let m = refuse("<a>\n<option timestep=\"0\"/>").unwrap();
        assert!(m.starts_with("line 2: <option timestep=\"0\">"), "{m}");
    }
}
