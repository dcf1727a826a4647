//! With the `python` feature the library sits in site-packages/metab_mujoco/ beside the
//! wheel `mujoco` (site-packages/mujoco/libmujoco.so.3.17.0): an rpath lets it load
//! even before `import mujoco`.
fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var_os("CARGO_FEATURE_PYTHON").is_some() {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-rpath,$ORIGIN/../mujoco");
    }
}
