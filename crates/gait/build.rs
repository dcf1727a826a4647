//! Embeds the repository's `models/` folder (issue #26, item 12): every file as
//! `(relative path, include_bytes!)`, so that an installed or copied `metab` can still run
//! its defaults ([`metab_gait::data`]).

use std::path::{Path, PathBuf};

fn walk(dir: &Path, base: &Path, out: &mut Vec<(String, PathBuf)>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("reading {}: {e}", dir.display()))
        .map(|e| e.expect("dir entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            walk(&p, base, out);
        } else {
            let rel = p.strip_prefix(base).expect("under models/");
            out.push((rel.to_str().expect("UTF-8 model path").to_owned(), p));
        }
    }
}

fn main() {
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let models = models.canonicalize().expect("models/ next to the crates");
    println!("cargo:rerun-if-changed={}", models.display());
    let mut files = Vec::new();
    walk(&models, &models, &mut files);
    let mut code = String::from("&[\n");
    for (rel, p) in &files {
        println!("cargo:rerun-if-changed={}", p.display());
        code += &format!(
            "    ({rel:?}, include_bytes!({:?})),\n",
            p.display().to_string()
        );
    }
    code += "]\n";
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR")).join("models.rs");
    std::fs::write(out, code).expect("writing models.rs");
}
