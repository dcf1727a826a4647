//! The README and the guide (`docs/*.md`) against the code: every relative link names a
//! file that exists and, after `#`, one of its headings; every shell block runs (in a
//! scratch folder linking `models/` and `crates/`, the `metab` under test first on
//! `PATH`), unless it is marked illustrative: its first line `# illustrative: why`, or the
//! line before it `<!-- illustrative: why -->`. The README keeps to 200 lines.
//!
//! Rust blocks are doctests of `metab-reproduce`, C blocks are run by
//! `crates/energy-capi/tests/docs_example.rs`, the README's Python block by
//! `tests/plugin/test_package.py`.

mod common;

use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and every page of docs/, relative to the repository.
fn pages() -> Vec<PathBuf> {
    let mut pages: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .expect("docs/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .map(|p| p.strip_prefix(root()).unwrap().to_path_buf())
        .collect();
    pages.sort();
    pages.insert(0, PathBuf::from("README.md"));
    pages
}

fn read(page: &Path) -> String {
    std::fs::read_to_string(root().join(page)).unwrap_or_else(|e| panic!("{}: {e}", page.display()))
}

/// A fenced code block.
#[derive(Debug)]
struct Block {
    /// Its info string (`sh`, `rust,no_run`, …).
    lang: String,
    /// 1-based line of its opening fence.
    line: usize,
    text: String,
    /// Why it is not run, when it is marked illustrative.
    illustrative: Option<String>,
}

/// The page's fenced blocks, and its other lines (outside any block) with their numbers.
fn split(md: &str) -> (Vec<Block>, Vec<(usize, &str)>) {
    let mut blocks = Vec::new();
    let mut prose = Vec::new();
    let mut open: Option<Block> = None;
    let mut previous = "";
    for (i, line) in md.lines().enumerate() {
        let fence = line.trim_start().starts_with("```");
        if fence && open.is_some() {
            let mut b = open.take().unwrap();
            if let Some(why) = b
                .text
                .lines()
                .next()
                .and_then(|l| l.strip_prefix("# illustrative:"))
            {
                b.illustrative.get_or_insert(why.trim().to_owned());
            }
            blocks.push(b);
            previous = line;
            continue;
        }
        match open.as_mut() {
            Some(b) => {
                b.text.push_str(line);
                b.text.push('\n');
            }
            None if fence => {
                let illustrative = previous
                    .trim()
                    .strip_prefix("<!-- illustrative:")
                    .and_then(|s| s.strip_suffix("-->"))
                    .map(|s| s.trim().to_owned());
                open = Some(Block {
                    lang: line.trim_start().trim_start_matches('`').trim().to_owned(),
                    line: i + 1,
                    text: String::new(),
                    illustrative,
                });
            }
            None => prose.push((i + 1, line)),
        }
        if !line.trim().is_empty() {
            previous = line;
        }
    }
    assert!(open.is_none(), "an unclosed code block");
    (blocks, prose)
}

/// A line without its inline code spans.
fn without_code(line: &str) -> String {
    let mut out = String::new();
    for (k, part) in line.split('`').enumerate() {
        if k % 2 == 0 {
            out.push_str(part);
        }
    }
    out
}

/// GitHub's anchor of a heading: lower case; letters, digits, `-` and `_` kept; spaces to
/// hyphens; everything else dropped.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a page's headings (a repeated one gets `-1`, `-2`, … as on GitHub).
fn anchors(md: &str) -> BTreeSet<String> {
    let (_, prose) = split(md);
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = BTreeSet::new();
    for (_, line) in prose {
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if hashes == 0 || hashes > 6 || !line[hashes..].starts_with(' ') {
            continue;
        }
        let a = anchor(&line[hashes..]);
        let n = seen.entry(a.clone()).or_insert(0);
        out.insert(if *n == 0 {
            a.clone()
        } else {
            format!("{a}-{n}")
        });
        *n += 1;
    }
    out
}

/// The `[text](target)` links of a page's prose: (line, target).
fn links(md: &str) -> Vec<(usize, String)> {
    let (_, prose) = split(md);
    let mut out = Vec::new();
    for (n, line) in prose {
        let line = without_code(line);
        let mut rest = line.as_str();
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            let Some(end) = after.find(')') else { break };
            let target = after[..end]
                .split_whitespace()
                .next()
                .unwrap_or("")
                .to_owned();
            out.push((n, target));
            rest = &after[end..];
        }
    }
    out
}

#[test]
fn every_link_names_a_file_and_heading_that_exist() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for page in pages() {
        let md = read(&page);
        for (line, target) in links(&md) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            checked += 1;
            let (file, heading) = match target.split_once('#') {
                Some((f, h)) => (f, Some(h)),
                None => (target.as_str(), None),
            };
            let path = if file.is_empty() {
                page.clone()
            } else {
                page.parent().unwrap().join(file)
            };
            let full = root().join(&path);
            if !full.exists() {
                broken.push(format!(
                    "{}:{line}: {target}: no file {}",
                    page.display(),
                    path.display()
                ));
                continue;
            }
            if let Some(h) = heading {
                let target_md = std::fs::read_to_string(&full).unwrap_or_default();
                if !anchors(&target_md).contains(h) {
                    broken.push(format!(
                        "{}:{line}: {target}: {} has no heading #{h}",
                        page.display(),
                        path.display()
                    ));
                }
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
    assert!(
        checked > 30,
        "only {checked} links found: is the parser broken?"
    );
}

#[test]
fn the_link_checker_finds_a_missing_file_and_a_missing_heading() {
    let md = "# Top: the `page`\n\nSee [a](other.md#x), [b](#top-the-page) and `[c](no)`.\n\n```sh\n[d](no)\n```\n## Top: the `page`\n";
    assert_eq!(
        links(md),
        vec![
            (3, "other.md#x".to_owned()),
            (3, "#top-the-page".to_owned())
        ]
    );
    let a = anchors(md);
    assert!(
        a.contains("top-the-page") && a.contains("top-the-page-1"),
        "{a:?}"
    );
    assert_eq!(
        anchor("2026-12-13: ACT_min 0.01 → 1e-4"),
        "2026-12-13-act_min-001--1e-4"
    );
}

#[test]
fn the_readme_keeps_to_200_lines() {
    let n = read(Path::new("README.md")).lines().count();
    assert!(n <= 200, "README.md has {n} lines; move detail into docs/");
}

#[test]
fn every_shell_block_is_runnable_or_says_why_not() {
    for page in pages() {
        let (blocks, _) = split(&read(&page));
        for b in blocks.iter().filter(|b| b.lang == "sh") {
            if let Some(why) = &b.illustrative {
                assert!(
                    !why.is_empty(),
                    "{}:{}: an illustrative block says why",
                    page.display(),
                    b.line
                );
            }
        }
        for b in &blocks {
            assert!(
                !b.lang.is_empty(),
                "{}:{}: a code block names its language (sh, rust, c, python, text)",
                page.display(),
                b.line
            );
        }
    }
}

/// A scratch folder for one page's commands: links to the repository's `models/` and
/// `crates/`.
fn scratch(page: &Path) -> PathBuf {
    let dir = common::temp_dir("docs", &page.to_string_lossy().replace(['/', '.'], "-"));
    std::fs::create_dir_all(&dir).unwrap();
    for d in ["models", "crates"] {
        std::os::unix::fs::symlink(root().join(d), dir.join(d)).unwrap();
    }
    dir
}

#[test]
fn the_runnable_shell_blocks_of_the_readme_and_the_guide_succeed() {
    let bin = Path::new(env!("CARGO_BIN_EXE_metab"))
        .parent()
        .unwrap()
        .to_path_buf();
    let path = std::env::join_paths(std::iter::once(bin).chain(std::env::split_paths(
        &std::env::var_os("PATH").unwrap_or_default(),
    )))
    .unwrap();
    let mut ran = 0;
    let mut failed = Vec::new();
    for page in pages() {
        let (blocks, _) = split(&read(&page));
        let runnable: Vec<&Block> = blocks
            .iter()
            .filter(|b| b.lang == "sh" && b.illustrative.is_none())
            .collect();
        if runnable.is_empty() {
            continue;
        }
        let dir = scratch(&page);
        for b in runnable {
            let t = std::time::Instant::now();
            let out = Command::new("bash")
                .args(["-e", "-o", "pipefail", "-c", &b.text])
                .current_dir(&dir)
                .env("PATH", &path)
                .output()
                .expect("bash runs");
            eprintln!(
                "{}:{}: {:.1} s",
                page.display(),
                b.line,
                t.elapsed().as_secs_f64()
            );
            ran += 1;
            if !out.status.success() {
                failed.push(format!(
                    "{}:{} ({}):\n{}\n--- stdout\n{}\n--- stderr\n{}",
                    page.display(),
                    b.line,
                    out.status,
                    b.text,
                    String::from_utf8_lossy(&out.stdout),
                    String::from_utf8_lossy(&out.stderr)
                ));
            }
        }
        if failed.is_empty() {
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n\n"));
    assert!(ran >= 5, "only {ran} shell blocks ran");
}

#[test]
fn every_page_with_a_rust_block_is_a_doctest_page() {
    let lib = std::fs::read_to_string(root().join("crates/reproduce/src/lib.rs")).unwrap();
    for page in pages() {
        let (blocks, _) = split(&read(&page));
        if blocks.iter().any(|b| b.lang.starts_with("rust")) {
            let include = format!("include_str!(\"../../../{}\")", page.display());
            assert!(
                lib.contains(&include),
                "{} has a Rust block: add #[doc = {include}] to the doctest module of crates/reproduce/src/lib.rs",
                page.display()
            );
        }
    }
}
