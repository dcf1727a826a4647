//! [`Mjcf`]: an MJCF file with its includes followed, checked before MuJoCo sees it
//! (issue #26, items 3 to 5).
//!
//! Every file is parsed as XML (entities decoded) and its numbers checked
//! ([`crate::precheck`]). Each `<include file=...>` is resolved against the folder of the
//! file that includes it, never the working directory, and replaced by the children of the
//! included file's `<mujoco>` element, as MuJoCo does. The result is one text that compiles
//! the same from any working directory ([`Model::from_mjcf`](crate::Model::from_mjcf)), and
//! the list of every file it was read from (so a run's identity can cover them all).

use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// How deep includes may nest (an include cycle is refused at this depth).
pub const MAX_INCLUDE_DEPTH: usize = 16;

/// An MJCF model read from its files, includes spliced in and every number checked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mjcf {
    origin: String,
    path: Option<PathBuf>,
    text: String,
    files: Vec<PathBuf>,
    includes: bool,
}

impl Mjcf {
    /// Reads and checks the MJCF file at `path` and every file it includes.
    ///
    /// # Errors
    /// [`Error::Load`] naming the file (and for a refused number its line, element and
    /// attribute): a file that cannot be read, is not well-formed XML or not UTF-8, an
    /// include without `file`, nested deeper than [`MAX_INCLUDE_DEPTH`] or whose root is
    /// not `<mujoco>`, a number MuJoCo 2.2 cannot survive.
    pub fn read(path: impl AsRef<Path>) -> Result<Mjcf> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let load = |message: String| Error::Load {
            origin: origin.clone(),
            message: unprefixed(&origin, message),
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| load(format!("cannot read {origin}: {e}")))?;
        let dir = path.parent().unwrap_or(Path::new(""));
        let mut files = vec![path.to_owned()];
        let text = gather(&text, &origin, dir, 0, &mut files).map_err(load)?;
        Ok(Mjcf {
            origin,
            path: Some(path.to_owned()),
            text,
            includes: files.len() > 1,
            files,
        })
    }

    /// Checks MJCF text whose includes are resolved against `dir` (the folder a file of
    /// this text would be in); `origin` names it in messages.
    ///
    /// # Errors
    /// As [`Mjcf::read`].
    pub fn from_text(xml: &str, dir: &Path, origin: &str) -> Result<Mjcf> {
        let mut files = Vec::new();
        let text = gather(xml, origin, dir, 0, &mut files).map_err(|message| Error::Load {
            origin: origin.to_owned(),
            message: unprefixed(origin, message),
        })?;
        Ok(Mjcf {
            origin: origin.to_owned(),
            path: None,
            text,
            includes: !files.is_empty(),
            files,
        })
    }

    /// The text MuJoCo compiles: the main file with every include spliced in.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// How the model is named in messages (the main file's path as given).
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// Every file read, the main file first (for [`Mjcf::read`]), then the included files
    /// in the order they were spliced in.
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }

    /// The main file, for a model [`Mjcf::read`] from one (MuJoCo resolves the model's
    /// asset files, meshes and textures, against its folder).
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// The same model (path, files) with other text, such as a copy edited for stepping.
    /// The text is compiled as it is: it is not checked again.
    pub fn with_text(&self, text: String) -> Mjcf {
        Mjcf {
            text,
            ..self.clone()
        }
    }

    /// Whether any file was included.
    pub fn has_includes(&self) -> bool {
        self.includes
    }
}

/// `message` without a leading `origin, ` or `origin: ` ([`Error::Load`] names the
/// origin already: a refused number of the main file read "cannot load MJCF m.xml: m.xml,
/// line 3: ..."); messages about an included file keep its name.
fn unprefixed(origin: &str, message: String) -> String {
    [", ", ": "]
        .iter()
        .find_map(|sep| message.strip_prefix(&format!("{origin}{sep}")))
        .map_or(message.clone(), str::to_owned)
}

/// `text` with what MuJoCo's parser (tinyxml2) accepts in comments but XML does not (`--`
/// inside a comment, a `-` just before its `-->`) blanked, byte for byte the same length.
fn lenient_comments(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.contains("<!--") {
        return text.into();
    }
    let mut out = text.as_bytes().to_vec();
    let mut i = 0;
    while let Some(start) = text[i..].find("<!--").map(|p| p + i + 4) {
        let Some(end) = text[start..].find("-->").map(|p| p + start) else {
            break; // unterminated: the parser says so
        };
        let dash = |j: usize| text.as_bytes()[j] == b'-';
        for (k, byte) in out.iter_mut().enumerate().take(end).skip(start) {
            if dash(k)
                && ((k + 1 < end && dash(k + 1)) || (k > start && dash(k - 1)) || k + 1 == end)
            {
                *byte = b' ';
            }
        }
        i = end + 3;
    }
    // only ASCII '-' became ASCII ' ': still UTF-8
    String::from_utf8(out).map_or_else(|_| text.into(), Into::into)
}

/// Whether `text` parses as XML (comments as MuJoCo reads them). A text that does not is
/// handed to MuJoCo as it is (its parser's message names the problem), after the text scan
/// of issue #17 ([`crate::precheck`]); its includes are then MuJoCo's to resolve.
pub(crate) fn well_formed(text: &str) -> bool {
    parse(&lenient_comments(text)).is_ok()
}

fn parse(text: &str) -> std::result::Result<roxmltree::Document<'_>, String> {
    let opts = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    roxmltree::Document::parse_with_options(text, opts)
        .map_err(|e| format!("not well-formed XML: {e}"))
}

/// `text` with each range replaced (ranges do not overlap).
fn splice(text: &str, mut edits: Vec<(Range<usize>, String)>) -> String {
    edits.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
    let mut out = text.to_owned();
    for (range, with) in edits {
        out.replace_range(range, &with);
    }
    out
}

/// The checked text of one file (`label`, in folder `dir`) with its includes spliced in;
/// the included files are appended to `files`.
fn gather(
    text: &str,
    label: &str,
    dir: &Path,
    depth: usize,
    files: &mut Vec<PathBuf>,
) -> std::result::Result<String, String> {
    let lenient = lenient_comments(text);
    let text: &str = &lenient;
    let doc = parse(text).map_err(|e| format!("{label}: {e}"))?;
    if let Some(message) = crate::precheck::refuse_in(&doc, label) {
        return Err(message);
    }
    let mut edits = Vec::new();
    for node in doc.descendants().filter(|n| n.has_tag_name("include")) {
        let line = doc.text_pos_at(node.range().start).row;
        let at = format!("{label}, line {line}: <include>");
        let file = node
            .attribute("file")
            .ok_or_else(|| format!("{at} has no file attribute"))?;
        if depth + 1 >= MAX_INCLUDE_DEPTH {
            return Err(format!(
                "{at}: includes nested deeper than {MAX_INCLUDE_DEPTH} (an include cycle?)"
            ));
        }
        let path = dir.join(file);
        let shown = path.display().to_string();
        let inner = std::fs::read_to_string(&path)
            .map_err(|e| format!("{at}: cannot read {shown}: {e}"))?;
        files.push(path.clone());
        let flat = gather(
            &inner,
            &shown,
            path.parent().unwrap_or(Path::new("")),
            depth + 1,
            files,
        )?;
        let inner_doc = parse(&flat).map_err(|e| format!("{shown}: {e}"))?;
        let root = inner_doc.root_element();
        if !root.has_tag_name("mujoco") {
            return Err(format!(
                "{shown}: an included file's root element must be <mujoco>, not <{}>",
                root.tag_name().name()
            ));
        }
        let children = match (root.first_child(), root.last_child()) {
            (Some(first), Some(last)) => flat[first.range().start..last.range().end].to_owned(),
            _ => String::new(),
        };
        edits.push((node.range(), children));
    }
    Ok(splice(text, edits))
}

#[cfg(test)]
mod tests {
    use super::*;

    struct TempDir(PathBuf);
    impl TempDir {
        fn new(name: &str) -> Self {
            let p = std::env::temp_dir().join(format!("mjcf-{name}-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&p);
            std::fs::create_dir_all(&p).unwrap();
            TempDir(p)
        }
    }
    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    /// MuJoCo reads comments XML refuses (`--` inside, `--->`): so does the check (the
    /// knee model's `<!-- a -- b -->` was refused as "not well-formed").
    #[test]
    fn comments_mujoco_reads_are_read() {
        let xml = "<mujoco><!-- a -- b ---><!----><!-- x--y --><worldbody/></mujoco>";
        let m = Mjcf::from_text(xml, Path::new(""), "t").unwrap();
        assert!(m.text().ends_with("<worldbody/></mujoco>"), "{}", m.text());
        let bad = "<mujoco><!-- -- --><geom pos=\"nan 0 0\"/></mujoco>";
        let e = Mjcf::from_text(bad, Path::new(""), "t")
            .unwrap_err()
            .to_string();
        assert!(e.contains("nan"), "{e}");
    }

    #[test]
    fn includes_resolve_against_the_including_file() {
        let dir = TempDir::new("nested");
        std::fs::create_dir_all(dir.0.join("sub")).unwrap();
        std::fs::write(
            dir.0.join("main.xml"),
            r#"<mujoco><include file="sub/a.xml"/><worldbody/></mujoco>"#,
        )
        .unwrap();
        std::fs::write(
            dir.0.join("sub/a.xml"),
            r#"<mujoco><include file="b.xml"/><option gravity="0 0 -9"/></mujoco>"#,
        )
        .unwrap();
        std::fs::write(
            dir.0.join("sub/b.xml"),
            r#"<mujoco><size nuser_geom="1"/></mujoco>"#,
        )
        .unwrap();
        let m = Mjcf::read(dir.0.join("main.xml")).unwrap();
        assert_eq!(
            m.text(),
            r#"<mujoco><size nuser_geom="1"/><option gravity="0 0 -9"/><worldbody/></mujoco>"#
        );
        assert_eq!(m.files().len(), 3);
        assert!(m.has_includes());

        // a refused number in an included file names that file, its line and attribute
        std::fs::write(
            dir.0.join("sub/b.xml"),
            "<mujoco>\n<default><geom pos=\"0 &#110;an 0\"/></default></mujoco>",
        )
        .unwrap();
        let e = Mjcf::read(dir.0.join("main.xml")).unwrap_err().to_string();
        assert!(
            e.contains("sub/b.xml, line 2: <geom pos=\"0 nan 0\">"),
            "{e}"
        );

        // a cycle ends at the depth limit
        std::fs::write(
            dir.0.join("sub/b.xml"),
            r#"<mujoco><include file="b.xml"/></mujoco>"#,
        )
        .unwrap();
        let e = Mjcf::read(dir.0.join("main.xml")).unwrap_err().to_string();
        assert!(e.contains("nested deeper"), "{e}");
    }
}
