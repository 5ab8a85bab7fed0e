#![warn(missing_docs)]
//! A generic FMI Co-Simulation wrapper, in the manner of the Modelica Reference-FMUs: one
//! model file (a [`Model`] implementation with its variable table) beside this layer, which
//! only translates. It knows nothing of the model's physics.
//!
//! What does not depend on the FMI version is here once: the variable table ([`variables`]),
//! the state machine ([`machine`]), the guard every call runs in and the value checks
//! ([`call`]), the bulk Real path ([`dispatch`]), logging ([`logging`]), FMU-state snapshots
//! and their serialized form ([`state`], [`fmu_state`]). Two thin layers translate C types
//! and function names: FMI 2.0 ([`abi`], [`instance`], [`description`], and
//! [`fmi2_export_cs!`] for the 34 C functions) and FMI 3.0 ([`abi3`], [`fmi3`],
//! [`description3`], and [`fmi3_export_cs!`]). The two sets of symbols differ by prefix, so
//! one binary carries both.
#![doc = include_str!("../../docs/workspace.md")]

pub mod abi;
pub mod abi3;
pub mod call;
pub mod describe;
pub mod description;
pub mod description3;
pub mod dispatch;
pub mod exports;
pub mod exports3;
pub mod finite;
pub mod fmi3;
pub mod fmu_state;
pub mod instance;
pub mod logging;
pub mod machine;
pub mod state;
pub mod variables;

pub use variables::{
    Causality, IntRange, RealBlock, RealRange, Unit, Value, VarType, Variability, Variable,
};

/// A model exported through this wrapper.
///
/// The wrapper checks every call against the state machine and every value against the
/// variable table (type, causality/variability versus state, finiteness, range) before it
/// reaches the model, so the accessors in the table never see a refused value.
pub trait Model: Clone + Send + Sized + 'static {
    /// `modelIdentifier`: the binary's name and the prefix of nothing (no function prefixes).
    const MODEL_IDENTIFIER: &'static str;
    /// `modelName`. Default: the model identifier.
    const MODEL_NAME: &'static str = Self::MODEL_IDENTIFIER;
    /// `guid` (FMI 2) and `instantiationToken` (FMI 3), in braces; instantiation refuses any
    /// other.
    const GUID: &'static str;
    /// `description` of the model. Default: none (empty).
    const DESCRIPTION: &'static str = "";
    /// `version` of the model. Default: none (empty).
    const VERSION: &'static str = "";
    /// `author`. Default: none (empty).
    const AUTHOR: &'static str = "";
    /// `license`. Default: none (empty).
    const LICENSE: &'static str = "";
    /// `<DefaultExperiment>` start time, stop time and step size, s.
    const DEFAULT_EXPERIMENT: (f64, f64, f64);

    /// The variable table; value reference = index.
    fn variables() -> &'static [Variable<Self>];
    /// Units used by the table, with their SI base-unit exponents. Default: none.
    fn units() -> &'static [Unit] {
        &[]
    }
    /// The model with every variable at its start value and internal state at rest.
    fn new() -> Self;
    /// Called before values are read, so outputs that follow inputs before the first step can be
    /// brought up to date. An error is reported as `fmi2Error`. Default: nothing to update.
    fn update_outputs(&mut self) -> Result<(), String> {
        Ok(())
    }
    /// Checks the whole configuration and prepares the first step (`fmi2ExitInitializationMode`).
    /// Default: nothing to check or prepare.
    fn exit_initialization(&mut self) -> Result<(), String> {
        Ok(())
    }
    /// Advances from `t` to `t + h`.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String>;
    /// Appends a pointer-free serialization of the whole model (values and internal state).
    fn save(&self, out: &mut Vec<u8>);
    /// Rebuilds a model from [`Model::save`]'s bytes, refusing anything inconsistent.
    fn load(bytes: &[u8]) -> Result<Self, String>;
    /// HTML fragment for `documentation/index.html`: how the model samples its inputs and
    /// advances its state per step, and where the method is documented. Default: none.
    fn documentation_html() -> String {
        String::new()
    }
    /// Checks a model just read by [`Model::load`] against the instance clock of the same
    /// serialized state (`fmi2SetupExperiment`'s start time and the current time, s): a model
    /// with a clock of its own refuses one that disagrees. Default: nothing to check.
    fn check_clock(&self, _start_time: f64, _time: f64) -> Result<(), String> {
        Ok(())
    }
    /// Told the start time of `fmi2SetupExperiment`, for models whose outputs before the first
    /// step depend on time (a signal generator). Default: ignored.
    fn set_start_time(&mut self, _start_time: f64) {}
    /// Blocks of consecutive Real variables stored as plain arrays, for the bulk path of
    /// `fmi2SetReal` / `fmi2GetReal` (see [`RealBlock`]). Default: none (every value through its
    /// row's accessor).
    fn real_blocks() -> &'static [RealBlock<Self>] {
        &[]
    }
}
