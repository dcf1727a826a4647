//! Numbers MuJoCo 2.2 cannot survive, refused before `mj_loadXML` sees the MJCF (issues
//! #17 and #26): nan/inf or astronomically large values in a site or geom position hang
//! `mj_loadXML` (inside `mj_setLengthRange`), and a timestep that is not > 0 makes every
//! fixed-duration run step forever.
//!
//! The MJCF is parsed as XML (`roxmltree`): entities and character references are decoded
//! as MuJoCo's parser decodes them (`pos="&#110;an 0 0"` is `nan 0 0`), comments and
//! element text are skipped, and every file an `<include file=...>` pulls in is read and
//! checked too, resolved against the folder of the file that includes it
//! ([`crate::Mjcf`]). Attributes that hold names or keywords are ignored, and every number
//! of the others must be finite; positions and sizes must lie within ±[`MAX_LENGTH_M`],
//! other numbers within ±[`MAX_NUMBER`].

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

/// The text scan of issue #17, for a file that is not well-formed XML (which MuJoCo's
/// parser may still read): the first number of `xml` that MuJoCo cannot survive, or `None`.
/// It does not decode character references nor follow includes.
pub(crate) fn refuse_text(xml: &str) -> Option<String> {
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

/// The first number of the parsed file `doc` (named `label` in messages) that MuJoCo
/// cannot survive, described (file, line, element, attribute, why), or `None`.
pub(crate) fn refuse_in(doc: &roxmltree::Document<'_>, label: &str) -> Option<String> {
    for node in doc.descendants().filter(roxmltree::Node::is_element) {
        for a in node.attributes() {
            if let Some(why) = check(a.name(), a.value()) {
                let line = doc.text_pos_at(a.range().start).row;
                return Some(format!(
                    "{label}, line {line}: <{} {}=\"{}\">: {why} (refused before MuJoCo 2.2, \
                     which hangs or steps forever on such values)",
                    node.tag_name().name(),
                    a.name(),
                    short(a.value())
                ));
            }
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
    } else if let Some(hex) = body.strip_prefix("0x") {
        // strtod reads hexadecimal floats: 0x1p5000 is inf
        let (mantissa, exp) = hex.split_once('p').unwrap_or((hex, "0"));
        let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        let digits = format!("{int}{frac}");
        let m = u128::from_str_radix(&digits[..digits.len().min(24)], 16).ok()? as f64;
        let exp: i32 = exp.parse().ok()?;
        let shift = 4 * (digits.len().min(24) as i32 - int.len() as i32);
        let x = m * 2f64.powi(exp.saturating_sub(shift));
        Some(if lc.starts_with('-') { -x } else { x })
    } else {
        // anything else is left to MuJoCo
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refuse(xml: &str) -> Option<String> {
        let doc = roxmltree::Document::parse(xml).unwrap();
        refuse_in(&doc, "m.xml")
    }

    #[test]
    fn numbers_keywords_and_names() {
        assert!(refuse(r#"<geom name="inf" type="sphere" size="0.1"/>"#).is_none());
        assert!(refuse(r#"<compiler angle="radian" inertiafromgeom="true"/>"#).is_none());
        assert!(refuse(r#"<geom pos="0 0 nan(1)"/>"#).is_some());
        assert!(refuse(r#"<geom pos='0 0 -inf'/>"#).is_some());
        assert!(refuse(r#"<geom pos="0 0 2e4"/>"#).is_some());
        assert!(refuse(r#"<motor gear="1e13"/>"#).is_some());
        assert!(refuse(r#"<motor gear="1e11"/>"#).is_none());
        assert!(refuse(r#"<a><!-- <geom pos="nan"/> --><geom pos="1 2 3"/></a>"#).is_none());
        let m = refuse("<a>\n<option timestep=\"0\"/></a>").unwrap();
        assert!(
            m.starts_with("m.xml, line 2: <option timestep=\"0\">"),
            "{m}"
        );
    }

    /// What the text scanner of issue #17 missed (issue #26, item 3): character
    /// references, an apostrophe in element text, hexadecimal floats.
    #[test]
    fn escapes_text_and_hex_are_seen_through() {
        assert!(refuse(r#"<geom pos="&#110;an 0.02 0"/>"#)
            .unwrap()
            .contains("nan"));
        assert!(refuse(r#"<geom pos="&#x6e;&#97;n 0 0"/>"#).is_some());
        let m = refuse("<a><b>it's</b><geom pos=\"nan 0 0\"/></a>").unwrap();
        assert!(m.contains("<geom pos=\"nan 0 0\">"), "{m}");
        assert!(refuse(r#"<geom pos="0x1p5000 0 0"/>"#).is_some());
        assert!(refuse(r#"<geom pos="0x1p3 0 0"/>"#).is_none());
        assert_eq!(number("0x1.8p1"), Some(3.0));
        assert_eq!(number("-0x10"), Some(-16.0));
    }
}
