//! `memory.x` (the flight budget) is found by the linker in the package directory.
fn main() {
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
}
