//! Abuse tests of the workspace's FMUs (controller, plant, reference) through their C ABI.
//!
//! - [`calls`]: a JSON format of FMI 2.0 call sequences (the fixed corpus in `corpus/`).
//! - [`exec`]: executes sequences against the real `.so` (loaded with libloading through the
//!   bindings `fmi-sys` generates from the official headers) and reports every status.
//! - `fmi-fuzz-run` (the binary): one process replaying sequences from files or stdin, one JSON
//!   line per call; the property test runs it as a child process so a crash or a hang is
//!   caught and reported, and `cargo xtask test` runs it under valgrind over the corpus.
//! - [`oracle`]: an independent model of the FMI 2.0.4 Co-Simulation state machine (§4.2.4)
//!   that says which statuses each call may return in each state.
//! - [`gen`]: proptest strategies for call sequences.
//! - [`fmi3`]: the same for FMI 3.0 Co-Simulation (call format, executor, oracle, generator),
//!   on the version-independent parts above (slots, values, records, state mutations).
//! - [`model_data`]: the CBOR-aware mutations of a state's model data.
//! - [`direct`]: plain in-process use of the C ABI (concurrency and soak tests).
//!
//! The runner, the executor and the tests need the feature `official-headers` (fmi-sys, whose
//! bindings bindgen generates with libclang): `cargo xtask test` installs libclang and runs them;
//! by hand, `cargo test -p fmi-fuzz --features official-headers`.
//!
//! # Long fuzzing campaigns
//!
//! The test command runs a bounded number of cases (`tests/fuzz_api.rs`: 64 cases of up to 6
//! sequences each, a few seconds). For a long campaign:
//!
//! ```text
//! cargo xtask fmu
//! FMI_FUZZ_CASES=100000 FMI_FUZZ_BATCH=16 cargo test --release -p fmi-fuzz --features official-headers --test fuzz_api
//! ```
//!
//! `FMI_FUZZ_CASES` is the number of proptest cases (each one child process), `FMI_FUZZ_BATCH`
//! the largest number of sequences per case, `FMI_FUZZ_TIMEOUT` the timeout per child in
//! seconds (default 20). A failure is shrunk and printed as a corpus file; save it under
//! `corpus/` to keep it as a regression case. `PROPTEST_RNG_SEED` is not used: set
//! `FMI_FUZZ_SEED` (u64) to vary or reproduce the stream of cases.
//!
//! The state campaign (`tests/state_campaign.rs`) mutates serialized states with the frame
//! kept valid, mostly one CBOR value of the model data replaced by an extreme one
//! ([`model_data`]); `FMI_FUZZ_STATE_MUTATIONS=10000` is the documented long run (README).

pub mod calls;
#[cfg(feature = "official-headers")]
pub mod direct;
#[cfg(feature = "official-headers")]
pub mod exec;
pub mod fmi3;
#[cfg(feature = "official-headers")]
pub mod fmu;
pub mod gen;
pub mod md;
pub mod model_data;
pub mod oracle;
