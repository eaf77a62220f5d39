//! `memory.x` (the flight budget) is found by the linker in the package directory. The `measure`
//! feature defines `_gotcha_measure`, which memory.x reads to enlarge RAM for measuring an overrun.
fn main() {
    if std::env::var_os("CARGO_FEATURE_MEASURE").is_some() {
        println!("cargo:rustc-link-arg=--defsym=_gotcha_measure=1");
    }
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
}
