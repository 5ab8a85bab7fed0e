//! The controller FMU's variable contract (docs/fmu-interface.md), connected by name: any FMU
//! declaring these names, causalities and types can be put in the loop.

use serde::{Deserialize, Serialize};

use fmi_schema::fmi2::Causality;

use fmi_import::ffi::Fmi2ValueReference;
use fmi_import::{FmuError, Instance, ModelInfo, VarType, VariableInfo};

/// The FMU's `allocation` parameter, typed; its integer codes are the contract's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(try_from = "i64", into = "i64")]
pub enum Allocation {
    /// 0: fault-unaware, k = 1 for every rotor.
    Nominal,
    /// 1: k estimated from commanded vs measured rotor speeds.
    Estimated,
    /// 2: k from the `k_ext` inputs (the host passes the plant's true effectiveness).
    External,
}

impl Allocation {
    /// The integer code of the `allocation` parameter.
    pub fn code(self) -> i64 {
        match self {
            Allocation::Nominal => 0,
            Allocation::Estimated => 1,
            Allocation::External => 2,
        }
    }

    /// From the parameter's code, naming `field` and the allowed codes on a bad value.
    pub fn from_code(code: i64, field: &str) -> Result<Self, String> {
        match code {
            0 => Ok(Allocation::Nominal),
            1 => Ok(Allocation::Estimated),
            2 => Ok(Allocation::External),
            _ => Err(format!(
                "{field} = {code}: allowed 0 (nominal), 1 (estimated) or 2 (external)"
            )),
        }
    }

    /// A word for reports.
    pub fn name(self) -> &'static str {
        match self {
            Allocation::Nominal => "nominal",
            Allocation::Estimated => "estimated",
            Allocation::External => "external",
        }
    }
}

impl TryFrom<i64> for Allocation {
    type Error = String;
    fn try_from(code: i64) -> Result<Self, String> {
        Allocation::from_code(code, "allocation")
    }
}

impl From<Allocation> for i64 {
    fn from(a: Allocation) -> i64 {
        a.code()
    }
}

/// Input names in the order of [`ControllerInputValues::to_array`].
pub const INPUT_NAMES: [&str; INPUT_COUNT] = [
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "phi",
    "theta",
    "psi",
    "p",
    "q",
    "r",
    "omega_meas[1]",
    "omega_meas[2]",
    "omega_meas[3]",
    "omega_meas[4]",
    "ref.z",
    "ref.phi",
    "ref.theta",
    "ref.psi",
    "ref.z_dot",
    "ref.phi_dot",
    "ref.theta_dot",
    "ref.psi_dot",
    "ref.z_ddot",
    "ref.phi_ddot",
    "ref.theta_ddot",
    "ref.psi_ddot",
    "k_ext[1]",
    "k_ext[2]",
    "k_ext[3]",
    "k_ext[4]",
];

/// Number of Real inputs the contract defines.
pub const INPUT_COUNT: usize = 32;

/// Real output names in the order of [`ControllerOutputValues`]'s fields.
pub const REAL_OUTPUT_NAMES: [&str; 16] = [
    "omega_cmd[1]",
    "omega_cmd[2]",
    "omega_cmd[3]",
    "omega_cmd[4]",
    "u.thrust",
    "u.tau_phi",
    "u.tau_theta",
    "u.tau_psi",
    "s.z",
    "s.phi",
    "s.theta",
    "s.psi",
    "k_est[1]",
    "k_est[2]",
    "k_est[3]",
    "k_est[4]",
];

/// The Boolean output.
pub const SATURATED: &str = "saturated";

/// One sample of the controller's inputs, SI units, frames as in the contract.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControllerInputValues {
    /// x, y, z world frame (z up), m.
    pub position: [f64; 3],
    /// vx, vy, vz world frame, m/s.
    pub velocity: [f64; 3],
    /// φ, θ, ψ (ZYX), rad.
    pub euler: [f64; 3],
    /// p, q, r body frame, rad/s.
    pub body_rates: [f64; 3],
    /// Measured rotor speeds, rad/s.
    pub omega_meas: [f64; 4],
    /// References z, φ, θ, ψ (m, rad).
    pub reference: [f64; 4],
    /// Their first derivatives.
    pub reference_rate: [f64; 4],
    /// Their second derivatives.
    pub reference_accel: [f64; 4],
    /// Rotor effectiveness supplied from outside (used with allocation = 2).
    pub k_ext: [f64; 4],
}

impl ControllerInputValues {
    /// The values in the order of [`INPUT_NAMES`].
    pub fn to_array(&self) -> [f64; INPUT_COUNT] {
        let mut a = [0.0; INPUT_COUNT];
        self.write_to(&mut a);
        a
    }

    /// Writes the values in the order of [`INPUT_NAMES`] to the first [`INPUT_COUNT`] elements
    /// of `out` (fixed offsets, so the copy is a few vector moves). Panics if `out` is shorter.
    pub fn write_to(&self, out: &mut [f64]) {
        let out = &mut out[..INPUT_COUNT];
        out[0..3].copy_from_slice(&self.position);
        out[3..6].copy_from_slice(&self.velocity);
        out[6..9].copy_from_slice(&self.euler);
        out[9..12].copy_from_slice(&self.body_rates);
        out[12..16].copy_from_slice(&self.omega_meas);
        out[16..20].copy_from_slice(&self.reference);
        out[20..24].copy_from_slice(&self.reference_rate);
        out[24..28].copy_from_slice(&self.reference_accel);
        out[28..32].copy_from_slice(&self.k_ext);
    }
}

/// One sample of the controller's outputs.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ControllerOutputValues {
    /// Rotor speed commands, rad/s.
    pub omega_cmd: [f64; 4],
    /// Virtual controls U1 (N), U2..U4 (N·m, body frame).
    pub u: [f64; 4],
    /// Sliding variables, channel order z, φ, θ, ψ.
    pub s: [f64; 4],
    /// Rotor effectiveness the allocator used.
    pub k_est: [f64; 4],
    /// A rotor limit was hit or an axis given up.
    pub saturated: bool,
}

/// A value for an FMU parameter or start value, as written in a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum StartValue {
    /// A Boolean.
    Boolean(bool),
    /// An integer (also accepted for Real variables).
    Integer(i64),
    /// A real number.
    Real(f64),
}

impl std::fmt::Display for StartValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StartValue::Boolean(b) => write!(f, "{b}"),
            StartValue::Integer(i) => write!(f, "{i}"),
            StartValue::Real(x) => write!(f, "{x}"),
        }
    }
}

/// Optional inputs: the position references, set when the FMU declares them (an FMU written for
/// the altitude/attitude contract alone is driven without them).
pub const HORIZONTAL_INPUT_NAMES: [&str; 6] = [
    "ref.x",
    "ref.y",
    "ref.x_dot",
    "ref.y_dot",
    "ref.x_ddot",
    "ref.y_ddot",
];

/// Optional Integer outputs: the flight mode and the rotor taken as lost.
pub const MODE_OUTPUT_NAMES: [&str; 2] = ["mode", "lost_rotor"];

/// Optional inputs: the attitude quaternion `[w, x, y, z]` (body → world), sent only when the
/// scenario selects it (`attitude_input = 1`).
pub const QUATERNION_INPUT_NAMES: [&str; 4] = ["q.w", "q.x", "q.y", "q.z"];

/// The optional variables of the contract that this FMU declares.
#[derive(Debug, Clone, Default)]
pub struct OptionalPorts {
    horizontal: Option<[Fmi2ValueReference; 6]>,
    mode: Option<[Fmi2ValueReference; 2]>,
    quaternion: Option<[Fmi2ValueReference; 4]>,
}

impl OptionalPorts {
    /// Looks the optional variables up by name; a group is used only when all of its names are
    /// declared with the right type and causality.
    pub fn connect(info: &ModelInfo) -> Self {
        let find = |names: &[&str], ty: VarType, causality: Causality| -> Option<Vec<u32>> {
            names
                .iter()
                .map(|n| {
                    info.variable(n)
                        .filter(|v| v.var_type == ty && v.causality == causality)
                        .map(|v| v.value_reference)
                })
                .collect()
        };
        OptionalPorts {
            horizontal: find(&HORIZONTAL_INPUT_NAMES, VarType::Real, Causality::Input)
                .and_then(|v| v.try_into().ok()),
            mode: find(&MODE_OUTPUT_NAMES, VarType::Integer, Causality::Output)
                .and_then(|v| v.try_into().ok()),
            quaternion: find(&QUATERNION_INPUT_NAMES, VarType::Real, Causality::Input)
                .and_then(|v| v.try_into().ok()),
        }
    }

    /// Stops sending the quaternion (the scenario does not select it).
    pub fn without_quaternion(mut self) -> Self {
        self.quaternion = None;
        self
    }

    /// (mode, lost rotor) if the FMU has them, (0, 0) otherwise.
    pub fn get_mode(&self, instance: &mut Instance<'_>) -> Result<[i32; 2], FmuError> {
        let mut v = [0; 2];
        self.read_mode(instance, &mut v)?;
        Ok(v)
    }

    /// [`OptionalPorts::get_mode`] into `out` (the master's per-step call: nothing moved
    /// through a `Result`).
    pub fn read_mode(
        &self,
        instance: &mut Instance<'_>,
        out: &mut [i32; 2],
    ) -> Result<(), FmuError> {
        match &self.mode {
            Some(vrs) => instance.get_integer(vrs, out),
            None => {
                *out = [0; 2];
                Ok(())
            }
        }
    }
}

/// Every Real input the host sets per step, in one `fmi2SetReal`: the contract's
/// [`INPUT_COUNT`] in the order of [`INPUT_NAMES`], then the six position references
/// ([`HORIZONTAL_INPUT_NAMES`]) when the FMU declares them, then the attitude quaternion
/// ([`QUATERNION_INPUT_NAMES`]) when declared and selected. One call instead of two halves the
/// per-call cost (checks, state machine, logging switch) on the FMU's side, and an FMU whose
/// variables lie in contiguous runs gets each run as one slice.
#[derive(Debug, Clone)]
pub struct StepInputs {
    vrs: [Fmi2ValueReference; STEP_INPUTS_MAX],
    /// Where the horizontal references sit in `vrs`, and where the quaternion does.
    horizontal_at: Option<usize>,
    quaternion_at: Option<usize>,
    len: usize,
}

/// The contract's 32 inputs, the 6 position references and the 4 quaternion components.
const STEP_INPUTS_MAX: usize = INPUT_COUNT + 6 + 4;

impl StepInputs {
    /// The references of `ports` and, when declared (and wanted), the position references and
    /// the attitude quaternion of `optional`.
    pub fn new(ports: &ControllerPorts, optional: &OptionalPorts) -> Self {
        let mut vrs = [0; STEP_INPUTS_MAX];
        vrs[..INPUT_COUNT].copy_from_slice(&ports.inputs);
        let mut len = INPUT_COUNT;
        let horizontal_at = optional.horizontal.map(|h| {
            vrs[len..len + 6].copy_from_slice(&h);
            len += 6;
            len - 6
        });
        let quaternion_at = optional.quaternion.map(|q| {
            vrs[len..len + 4].copy_from_slice(&q);
            len += 4;
            len - 4
        });
        StepInputs {
            vrs,
            horizontal_at,
            quaternion_at,
            len,
        }
    }

    /// Sets `values`, (if the FMU has them) `horizontal` (x_d, y_d, their rates and
    /// accelerations, world frame) and (if sent) the attitude quaternion `[w, x, y, z]`
    /// (body to world) in one `fmi2SetReal`.
    pub fn set(
        &self,
        instance: &mut Instance<'_>,
        values: &ControllerInputValues,
        horizontal: &[f64; 6],
        quaternion: &[f64; 4],
    ) -> Result<(), FmuError> {
        let mut all = [0.0; STEP_INPUTS_MAX];
        values.write_to(&mut all);
        if let Some(at) = self.horizontal_at {
            all[at..at + 6].copy_from_slice(horizontal);
        }
        if let Some(at) = self.quaternion_at {
            all[at..at + 4].copy_from_slice(quaternion);
        }
        instance.set_real(&self.vrs[..self.len], &all[..self.len])
    }
}

/// The contract's value references, found by name.
#[derive(Debug, Clone)]
pub struct ControllerPorts {
    inputs: [Fmi2ValueReference; INPUT_COUNT],
    real_outputs: [Fmi2ValueReference; 16],
    saturated: Fmi2ValueReference,
}

fn describe(v: &VariableInfo) -> String {
    format!("{:?} with causality {}", v.var_type, v.causality)
}

impl ControllerPorts {
    /// Looks every contract variable up by name, checking type and causality; the error lists
    /// every missing name at once.
    pub fn connect(info: &ModelInfo) -> Result<Self, FmuError> {
        let mut missing = Vec::new();
        let mut find = |name: &str, ty: VarType, causality: Causality| -> Result<u32, FmuError> {
            match info.variable(name) {
                None => {
                    missing.push(name.to_string());
                    Ok(0)
                }
                Some(v) if v.var_type != ty || v.causality != causality => {
                    Err(FmuError::WrongVariable {
                        name: name.into(),
                        expected: format!("{ty:?} with causality {causality}"),
                        found: describe(v),
                    })
                }
                Some(v) => Ok(v.value_reference),
            }
        };
        let mut inputs = [0; INPUT_COUNT];
        for (i, name) in INPUT_NAMES.iter().enumerate() {
            inputs[i] = find(name, VarType::Real, Causality::Input)?;
        }
        let mut real_outputs = [0; 16];
        for (i, name) in REAL_OUTPUT_NAMES.iter().enumerate() {
            real_outputs[i] = find(name, VarType::Real, Causality::Output)?;
        }
        let saturated = find(SATURATED, VarType::Boolean, Causality::Output)?;
        if !missing.is_empty() {
            return Err(FmuError::MissingVariables(missing));
        }
        Ok(ControllerPorts {
            inputs,
            real_outputs,
            saturated,
        })
    }

    /// Sets all inputs in one `fmi2SetReal`.
    pub fn set_inputs(
        &self,
        instance: &mut Instance<'_>,
        values: &ControllerInputValues,
    ) -> Result<(), FmuError> {
        instance.set_real(&self.inputs, &values.to_array())
    }

    /// Reads all outputs (one `fmi2GetReal`, one `fmi2GetBoolean`).
    pub fn get_outputs(
        &self,
        instance: &mut Instance<'_>,
    ) -> Result<ControllerOutputValues, FmuError> {
        let mut out = ControllerOutputValues::default();
        self.read_outputs(instance, &mut out)?;
        Ok(out)
    }

    /// [`ControllerPorts::get_outputs`] into `out` (the master's per-step call: the Real
    /// outputs read straight into their fields, nothing moved through a `Result`).
    pub fn read_outputs(
        &self,
        instance: &mut Instance<'_>,
        out: &mut ControllerOutputValues,
    ) -> Result<(), FmuError> {
        let mut r = [0.0; 16];
        instance.get_real(&self.real_outputs, &mut r)?;
        let mut sat = [false];
        instance.get_boolean(&[self.saturated], &mut sat)?;
        let four = |k: usize| [r[k], r[k + 1], r[k + 2], r[k + 3]];
        out.omega_cmd = four(0);
        out.u = four(4);
        out.s = four(8);
        out.k_est = four(12);
        out.saturated = sat[0];
        Ok(())
    }
}

/// Sets a parameter (or the start value of an input) by name before initialisation, checking
/// that it exists, may be set, and that the value fits its type.
pub fn set_start_value(
    instance: &mut Instance<'_>,
    name: &str,
    value: StartValue,
) -> Result<(), FmuError> {
    let info = instance.fmu().info();
    let Some(v) = info.variable(name) else {
        let close: Vec<&str> = info
            .variables
            .values()
            .filter(|v| v.causality == Causality::Parameter)
            .map(|v| v.name.as_str())
            .collect();
        return Err(FmuError::BadValue {
            name: name.into(),
            reason: format!(
                "no such variable in the FMU; its parameters are: {}",
                close.join(", ")
            ),
        });
    };
    if !matches!(v.causality, Causality::Parameter | Causality::Input) {
        return Err(FmuError::BadValue {
            name: name.into(),
            reason: format!(
                "has causality {}; only parameters and inputs can be given start values",
                v.causality
            ),
        });
    }
    let vr = v.value_reference;
    let mismatch = |ty: &str| FmuError::BadValue {
        name: name.into(),
        reason: format!("is {ty} in the FMU but was given {value}"),
    };
    match (v.var_type, value) {
        (VarType::Real, StartValue::Real(x)) => instance.set_real(&[vr], &[x]),
        (VarType::Real, StartValue::Integer(i)) => instance.set_real(&[vr], &[i as f64]),
        (VarType::Integer | VarType::Enumeration, StartValue::Integer(i)) => {
            let i = i32::try_from(i).map_err(|_| FmuError::BadValue {
                name: name.into(),
                reason: format!("{i} is outside the 32-bit integer range"),
            })?;
            instance.set_integer(&[vr], &[i])
        }
        (VarType::Boolean, StartValue::Boolean(b)) => instance.set_boolean(&[vr], &[b]),
        (VarType::Real, _) => Err(mismatch("Real")),
        (VarType::Integer | VarType::Enumeration, _) => Err(mismatch("Integer")),
        (VarType::Boolean, _) => Err(mismatch("Boolean")),
        (VarType::String, _) => Err(mismatch("String")),
    }
}
