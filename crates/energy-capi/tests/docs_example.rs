//! The C blocks of the README and of `docs/c-abi.md`: each compiled with `cc` against the
//! checked-in header and the built `libmetab_energy_capi.so`, run, and its output checked
//! against the line the page says it prints (`` It prints `…` ``).

mod common;

use std::path::Path;
use std::process::Command;

use common::{library_dir, manifest_dir, scratch};

/// The ```` ```c ```` blocks of a Markdown file, with the line each page says it prints.
fn c_blocks(page: &Path) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(page).unwrap_or_else(|e| panic!("{}: {e}", page.display()));
    let mut blocks = Vec::new();
    let mut rest = text.as_str();
    while let Some(start) = rest.find("\n```c\n") {
        let body = &rest[start + "\n```c\n".len()..];
        let end = body.find("\n```").expect("a closed block");
        let code = body[..end + 1].to_owned();
        let after = &body[end..];
        let said = after
            .split_once("It prints `")
            .and_then(|(_, s)| s.split_once('`'))
            .map(|(line, _)| line.to_owned())
            .unwrap_or_else(|| panic!("{}: no \"It prints `…`\" after a C block", page.display()));
        blocks.push((code, said));
        rest = &body[end..];
    }
    blocks
}

fn compile_and_run(code: &str, tag: &str) -> String {
    let lib = library_dir();
    let src = scratch(&format!("{tag}.c"));
    let exe = scratch(tag);
    std::fs::write(&src, code).unwrap();
    let cc = Command::new("cc")
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror"])
        .arg(&src)
        .arg("-I")
        .arg(manifest_dir().join("include"))
        .arg("-L")
        .arg(&lib)
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .args(["-lmetab_energy_capi", "-lm", "-o"])
        .arg(&exe)
        .output()
        .expect("cc runs (gcc is part of the test environment)");
    let _ = std::fs::remove_file(&src);
    assert!(
        cc.status.success(),
        "cc failed on\n{code}\n{}",
        String::from_utf8_lossy(&cc.stderr)
    );
    let out = Command::new(&exe).output().expect("the example runs");
    let _ = std::fs::remove_file(&exe);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn the_c_blocks_of_the_readme_and_the_guide_print_what_they_say() {
    let root = manifest_dir().join("../..");
    let mut n = 0;
    for page in ["README.md", "docs/c-abi.md"] {
        for (k, (code, said)) in c_blocks(&root.join(page)).iter().enumerate() {
            let tag = format!("docs-{}-{k}", page.replace(['/', '.'], "-"));
            let printed = compile_and_run(code, &tag);
            assert_eq!(printed.trim_end(), said, "{page}, C block {}", k + 1);
            n += 1;
        }
    }
    assert!(n >= 2, "the README and docs/c-abi.md each hold a C example");
}
