//! Says, in the test listing, what the fuzz tests need when they are not built: the runner and
//! every test load the FMU through fmi-sys, whose bindings bindgen generates with libclang, so
//! they sit behind the feature `official-headers`.

#[cfg(not(feature = "official-headers"))]
#[test]
#[ignore = "not built: the fuzz runner, corpus, property, concurrency and soak tests need libclang for bindgen (fmi-sys); `cargo xtask test` installs it and runs them, or install libclang-dev and run `cargo test -p fmi-fuzz --features official-headers`"]
fn fuzz_tests_through_the_official_headers() {}
