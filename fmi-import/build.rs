//! Compiles the C shim that turns FMI 2.0's variadic logger callback into a formatted string.
fn main() {
    println!("cargo:rerun-if-changed=c/logger.c");
    cc::Build::new()
        .file("c/logger.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("fmi_import_logger");
}
