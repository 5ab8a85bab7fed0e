//! Says, in the test listing, what the checks against the official FMI 2.0 and 3.0 headers need when
//! they are not built: `fmi_abi`, `fmi3_abi`, `fmi_c_logger` and `fmi_package` use fmi-sys, whose bindings
//! bindgen generates with libclang, so they sit behind the feature `official-headers` and a
//! bare Rust toolchain still builds and runs every other test.

#[cfg(not(feature = "official-headers"))]
#[test]
#[ignore = "not built: the checks against the official FMI 2.0 and 3.0 headers (fmi_abi, fmi3_abi, fmi_c_logger, fmi_package) need libclang for bindgen; `cargo xtask test` installs it and runs them, or install libclang-dev and run `cargo test -p fmu-controller --features official-headers`"]
fn checks_against_the_official_headers() {}
