//! Compiles the host's C logging shim: FMI 2.0's logger callback is C-variadic, and defining a
//! variadic function is not possible in stable Rust, so a few lines of C format the message with
//! `vsnprintf` and hand the finished string to Rust.

fn main() {
    println!("cargo:rerun-if-changed=src/fmi2/logger_shim.c");
    cc::Build::new()
        .file("src/fmi2/logger_shim.c")
        .warnings(true)
        .compile("ftsta_host_logger");
}
