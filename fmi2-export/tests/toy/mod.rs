//! A small model for the export layer's own tests: a first-order lag `x' = (k·u − x)/τ`
//! advanced exactly over each step (`x ← k·u + (x − k·u)·e^(−h/τ)`), with an input `u`, a fixed
//! parameter `tau` (s), a tunable gain `k`, an Integer `mode` (0: lag, 1: hold) and a Boolean
//! `enabled`; outputs `x` and `steps` (number of steps taken). The exact solution is the
//! independent reference the tests compare the FMU's outputs with.
#![allow(dead_code)]

use fmi2_export::{
    Causality, IntRange, Model, RealBlock, RealRange, Unit, Value, Variability, Variable,
};

/// The toy model: plain data, stepped exactly.
#[derive(Clone, Debug, PartialEq)]
pub struct Lag {
    /// Input `u` and gain `k`, a block (value references 0, 1).
    pub inputs: [f64; 2],
    /// Time constant τ, s.
    pub tau: f64,
    /// 0: lag, 1: hold the output.
    pub mode: i32,
    /// Off: the output stays at zero.
    pub enabled: bool,
    /// State and output `x`.
    pub x: f64,
    /// Steps taken.
    pub steps: i32,
}

/// Value references of the table.
pub const U: u32 = 0;
/// Gain.
pub const K: u32 = 1;
/// Time constant.
pub const TAU: u32 = 2;
/// Mode.
pub const MODE: u32 = 3;
/// Enabled.
pub const ENABLED: u32 = 4;
/// Output.
pub const X: u32 = 5;
/// Steps taken.
pub const STEPS: u32 = 6;

static TABLE: &[Variable<Lag>] = &[
    Variable {
        name: "u",
        description: "Input of the lag",
        causality: Causality::Input,
        variability: Variability::Continuous,
        value: Value::Real {
            unit: "",
            range: RealRange::FINITE,
            get: |m| m.inputs[0],
            set: Some(|m, v| m.inputs[0] = v),
        },
        initial_dependencies: &[],
    },
    Variable {
        name: "k",
        description: "Gain",
        causality: Causality::Parameter,
        variability: Variability::Tunable,
        value: Value::Real {
            unit: "",
            range: RealRange::closed(-10.0, 10.0),
            get: |m| m.inputs[1],
            set: Some(|m, v| m.inputs[1] = v),
        },
        initial_dependencies: &[],
    },
    Variable {
        name: "tau",
        description: "Time constant",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        value: Value::Real {
            unit: "s",
            range: RealRange::POSITIVE,
            get: |m| m.tau,
            set: Some(|m, v| m.tau = v),
        },
        initial_dependencies: &[],
    },
    Variable {
        name: "mode",
        description: "0: lag, 1: hold",
        causality: Causality::Parameter,
        variability: Variability::Tunable,
        value: Value::Integer {
            range: IntRange {
                min: 0,
                max: 1,
                even: false,
            },
            get: |m| m.mode,
            set: Some(|m, v| m.mode = v),
        },
        initial_dependencies: &[],
    },
    Variable {
        name: "enabled",
        description: "Off: the output stays at zero",
        causality: Causality::Input,
        variability: Variability::Discrete,
        value: Value::Boolean {
            get: |m| m.enabled,
            set: Some(|m, v| m.enabled = v),
        },
        initial_dependencies: &[],
    },
    Variable {
        name: "x",
        description: "Output of the lag",
        causality: Causality::Output,
        variability: Variability::Continuous,
        value: Value::Real {
            unit: "",
            range: RealRange::FINITE,
            get: |m| m.x,
            set: None,
        },
        initial_dependencies: &["u", "k"],
    },
    Variable {
        name: "steps",
        description: "Steps taken",
        causality: Causality::Output,
        variability: Variability::Discrete,
        value: Value::Integer {
            range: IntRange {
                min: 0,
                max: i32::MAX,
                even: false,
            },
            get: |m| m.steps,
            set: None,
        },
        initial_dependencies: &[],
    },
];

static BLOCKS: &[RealBlock<Lag>] = &[RealBlock {
    first: 0,
    len: 2,
    values: |m| &m.inputs,
    values_mut: Some(|m| &mut m.inputs),
    changed: |_| {},
}];

impl Model for Lag {
    const MODEL_IDENTIFIER: &'static str = "Lag";
    const GUID: &'static str = "{6c61670a-0000-4000-8000-000000000001}";
    const DESCRIPTION: &'static str = "First-order lag (export-layer test model)";
    const VERSION: &'static str = "1";
    const AUTHOR: &'static str = "tests";
    const LICENSE: &'static str = "MIT OR Apache-2.0";
    const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 1.0, 0.01);

    fn variables() -> &'static [Variable<Self>] {
        TABLE
    }
    fn units() -> &'static [Unit] {
        const UNITS: &[Unit] = &[Unit::new("s", 0, 0, 1, 0)];
        UNITS
    }
    fn new() -> Self {
        Lag {
            inputs: [0.0, 1.0],
            tau: 0.5,
            mode: 0,
            enabled: true,
            x: 0.0,
            steps: 0,
        }
    }
    fn exit_initialization(&mut self) -> Result<(), String> {
        if self.tau > 1e6 {
            return Err(format!(
                "tau = {} is out of range: allowed (0, 1e6]",
                self.tau
            ));
        }
        Ok(())
    }
    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        let target = self.inputs[1] * self.inputs[0];
        if !self.enabled {
            self.x = 0.0;
        } else if self.mode == 0 {
            self.x = target + (self.x - target) * (-h / self.tau).exp();
        }
        self.steps += 1;
        Ok(())
    }
    fn save(&self, out: &mut Vec<u8>) {
        for v in [self.inputs[0], self.inputs[1], self.tau, self.x] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&self.mode.to_le_bytes());
        out.extend_from_slice(&self.steps.to_le_bytes());
        out.push(self.enabled as u8);
    }
    fn load(bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() != 4 * 8 + 4 + 4 + 1 {
            return Err(format!("model bytes: {} bytes, expected 41", bytes.len()));
        }
        let f = |i: usize| f64::from_le_bytes(bytes[8 * i..8 * i + 8].try_into().unwrap());
        let i = |o: usize| i32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
        let enabled = match bytes[40] {
            0 => false,
            1 => true,
            b => return Err(format!("enabled byte {b}: allowed 0 or 1")),
        };
        Ok(Lag {
            inputs: [f(0), f(1)],
            tau: f(2),
            x: f(3),
            mode: i(32),
            steps: i(36),
            enabled,
        })
    }
    fn documentation_html() -> String {
        "<p>A first-order lag, stepped exactly.</p>".into()
    }
    fn real_blocks() -> &'static [RealBlock<Self>] {
        BLOCKS
    }
}

/// The closed-form response at time `t` from `x0` at 0 with constant `k·u`.
pub fn exact(x0: f64, ku: f64, tau: f64, t: f64) -> f64 {
    ku + (x0 - ku) * (-t / tau).exp()
}

/// Messages the importer's logger received: (status, category, message).
pub type Log = std::sync::Mutex<Vec<(u32, String, String)>>;

/// An FMI 2.0 Co-Simulation instance of [`Lag`] called `name`, through the layer's generic
/// `instantiate`, its logger `logger` (environment `env`); NULL if refused.
pub fn instantiate_fmi2(
    name: &std::ffi::CStr,
    logger: fmi2_export::abi::fmi2FixedLogger,
    env: *mut std::ffi::c_void,
) -> fmi2_export::abi::fmi2Component {
    use fmi2_export::abi::*;
    // SAFETY: the layer calls the logger with exactly one `char*` after the format, which the
    // Linux x86-64 and aarch64 ABIs pass like a sixth fixed argument.
    let logger = unsafe { fixed_logger_as_callback(logger) };
    let callbacks = fmi2CallbackFunctions {
        logger,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: env,
    };
    let guid = std::ffi::CString::new(Lag::GUID).unwrap();
    // SAFETY: NUL-terminated strings and callbacks, which the layer copies.
    unsafe {
        fmi2_export::instance::instantiate::<Lag>(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        )
    }
}
