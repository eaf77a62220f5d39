//! Selects the ground capacity profile for the shared core sources (core/src/limits.rs, `Profile`).
fn main() {
    println!("cargo::rustc-check-cfg=cfg(gotcha_profile, values(\"ground\"))");
    println!("cargo::rustc-cfg=gotcha_profile=\"ground\"");
}
