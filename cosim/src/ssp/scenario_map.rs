//! A scenario as an archive: the plant and reference FMUs' parameters of a scenario and the
//! closed loop of the three FMUs written from it.

use std::path::{Path, PathBuf};

use crate::contract::StartValue;
use crate::scenario::{Reference, Scenario};
use fmi_import::VarType;
use fmu_plant::{fault_kind_code, motor_kind};
use fmu_reference::kind as reference_kind;
use quadrotor_plant::{InitialState, MotorModel, PlantConfig};

use super::*;

/// The archive name of a scenario: its name in CamelCase (`paper-fault` → `PaperFault`).
pub fn archive_name(scenario: &Scenario) -> String {
    scenario
        .name
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(|w| {
            let mut cs = w.chars();
            match cs.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + cs.as_str(),
                None => String::new(),
            }
        })
        .collect()
}

/// Number of fault-event slots of QuadrotorPlant.fmu (`fault[1..=4].*`): the plant FMU's own.
pub const PLANT_FAULT_SLOTS: usize = fmu_plant::FAULT_SLOTS;

/// The QuadrotorPlant.fmu parameters of a plant configuration, initial state and noise seed,
/// under the FMU's names (see its documentation). Every parameter the configuration decides is
/// listed, except a Boolean that is false (its start value): fmpy 0.3 reads any Boolean value
/// text as true. Errors name what the FMU cannot hold.
pub fn plant_parameters(
    config: &PlantConfig,
    initial: &InitialState,
    seed: u64,
) -> Result<Vec<(String, StartValue)>, SspError> {
    // Every option named, so that a new plant option cannot be left out of the archive
    // silently: it fails to compile here until it is mapped or refused.
    let PlantConfig {
        params: _,
        motor: _,
        faults,
        sensor_noise: _,
        disturbance,
        yaw_damping: _,
        ground: _,
        ground_height: _,
        substeps: _,
        computation_delay_steps: _,
    } = config;
    if faults.len() > PLANT_FAULT_SLOTS {
        return Err(SspError::Scenario(format!(
            "`plant.faults` has {} events: QuadrotorPlant.fmu holds at most {PLANT_FAULT_SLOTS}",
            faults.len()
        )));
    }
    if disturbance.is_some() {
        return Err(SspError::Scenario(
            "`plant.disturbance` is not available in QuadrotorPlant.fmu (it has no external \
             force or torque): allowed none"
                .into(),
        ));
    }
    let seed = i32::try_from(seed).map_err(|_| {
        SspError::Scenario(format!(
            "`seed` = {seed} is out of range for QuadrotorPlant.fmu: allowed 0..=2147483647"
        ))
    })?;
    let real = |n: &str, v: f64| (n.to_string(), StartValue::Real(v));
    let int = |n: &str, v: i64| (n.to_string(), StartValue::Integer(v));
    let code = |c: i32| i64::from(c);
    let p = &config.params;
    let mut out = vec![
        real("mass", p.mass),
        real("arm_length", p.arm_length),
        real("rotor_inertia", p.rotor_inertia),
        real("inertia_x", p.inertia_x),
        real("inertia_y", p.inertia_y),
        real("inertia_z", p.inertia_z),
        real("thrust_coefficient", p.thrust_coefficient),
        real("drag_coefficient", p.drag_coefficient),
        real("omega_max", p.omega_max),
        real("gravity", p.gravity),
    ];
    match config.motor {
        MotorModel::Ideal => out.push(int("motor.kind", code(motor_kind::IDEAL))),
        MotorModel::FirstOrder {
            time_constant,
            time_constant_down,
            slew_limit,
        } => {
            out.push(int("motor.kind", code(motor_kind::FIRST_ORDER)));
            out.push(real("motor.time_constant", time_constant));
            out.push(real(
                "motor.time_constant_down",
                time_constant_down.unwrap_or(0.0),
            ));
            out.push(real("motor.slew_limit", slew_limit.unwrap_or(0.0)));
        }
    }
    for (i, f) in config.faults.iter().enumerate() {
        let n = i + 1;
        let kind = code(fault_kind_code(f.kind));
        out.push(int(&format!("fault[{n}].rotor"), f.rotor as i64));
        out.push(real(&format!("fault[{n}].time"), f.time));
        out.push(int(&format!("fault[{n}].kind"), kind));
        if let Some(level) = f.level {
            out.push(real(&format!("fault[{n}].level"), level));
        }
    }
    let noise = &config.sensor_noise;
    out.extend([
        real("sensor_noise.position", noise.position),
        real("sensor_noise.velocity", noise.velocity),
        real("sensor_noise.euler", noise.euler),
        real("sensor_noise.body_rates", noise.body_rates),
        real("sensor_noise.rotor_speeds", noise.rotor_speeds),
        int("seed", i64::from(seed)),
        real("yaw_damping", config.yaw_damping),
        real("ground_height", config.ground_height),
        int("substeps", config.substeps as i64),
        int(
            "computation_delay_steps",
            config.computation_delay_steps as i64,
        ),
    ]);
    if config.ground {
        out.push(("ground".to_string(), StartValue::Boolean(true)));
    }
    for (name, v) in ["x", "y", "z"].iter().zip(initial.position) {
        out.push(real(&format!("initial.{name}"), v));
    }
    for (name, v) in ["vx", "vy", "vz"].iter().zip(initial.velocity) {
        out.push(real(&format!("initial.{name}"), v));
    }
    for (name, v) in ["phi", "theta", "psi"].iter().zip(initial.euler) {
        out.push(real(&format!("initial.{name}"), v));
    }
    for (name, v) in ["p", "q", "r"].iter().zip(initial.body_rates) {
        out.push(real(&format!("initial.{name}"), v));
    }
    Ok(out)
}

/// Largest number of samples of a Reference.fmu table: the reference FMU's own.
pub const REFERENCE_TABLE_POINTS: usize = fmu_reference::TABLE_POINTS;

/// The Reference.fmu parameters of one channel (one of [`fmu_reference::CHANNEL_NAMES`]): its kind
/// code ([`fmu_reference::kind`]) and the fields that kind uses.
pub fn reference_parameters(
    r: &Reference,
    channel: &str,
) -> Result<Vec<(String, StartValue)>, SspError> {
    let real = |f: &str, v: f64| (format!("{channel}.{f}"), StartValue::Real(v));
    let kind = |k: i32| (format!("{channel}.kind"), StartValue::Integer(i64::from(k)));
    Ok(match r {
        Reference::Constant(v) => vec![kind(reference_kind::CONSTANT), real("value", *v)],
        Reference::Step { from, to, time } => vec![
            kind(reference_kind::STEP),
            real("from", *from),
            real("to", *to),
            real("time", *time),
        ],
        Reference::Sine {
            amplitude,
            omega,
            phase,
            offset,
        } => vec![
            kind(reference_kind::SINE),
            real("amplitude", *amplitude),
            real("angular_frequency", *omega),
            real("phase", *phase),
            real("offset", *offset),
        ],
        Reference::Table { t, v } => {
            if t.len() > REFERENCE_TABLE_POINTS {
                return Err(SspError::Scenario(format!(
                    "`reference.{channel}` is a table of {} samples: Reference.fmu holds at most {REFERENCE_TABLE_POINTS}",
                    t.len()
                )));
            }
            let mut out = vec![
                kind(reference_kind::TABLE),
                (
                    format!("{channel}.table_points"),
                    StartValue::Integer(t.len() as i64),
                ),
            ];
            for (k, (tk, vk)) in t.iter().zip(v).enumerate() {
                out.push(real(&format!("table.t[{}]", k + 1), *tk));
                out.push(real(&format!("table.v[{}]", k + 1), *vk));
            }
            out
        }
    })
}

/// Checks each parameter against the component's variables (a parameter of that name and
/// type), converting an integer given for a Real.
fn typed_parameters(
    component: &str,
    variables: &[VariableSpec],
    params: Vec<(String, StartValue)>,
) -> Result<Vec<(String, StartValue)>, SspError> {
    params
        .into_iter()
        .map(|(n, v)| {
            let Some(spec) = variables.iter().find(|s| s.name == n && s.kind.is_none()) else {
                return Err(SspError::Scenario(format!(
                    "`{n}` is not a parameter of the {component} FMU"
                )));
            };
            let v = match (spec.var_type, v) {
                (VarType::Real, StartValue::Integer(i)) => StartValue::Real(i as f64),
                (VarType::Real, v @ StartValue::Real(_)) => v,
                (VarType::Integer | VarType::Enumeration, v @ StartValue::Integer(_)) => v,
                (VarType::Boolean, v @ StartValue::Boolean(_)) => v,
                (t, v) => {
                    return Err(SspError::Scenario(format!(
                        "{component} parameter `{n}` is {t:?} in the FMU but the scenario gives {v}"
                    )))
                }
            };
            Ok((n, v))
        })
        .collect()
}

/// Refuses what a scenario has and the three FMUs wired by name cannot reproduce, naming the
/// scenario field and what is allowed. (The plant options the plant FMU lacks are refused by
/// [`plant_parameters`], a reference the reference FMU cannot hold by [`reference_parameters`].)
fn check_expressible(scenario: &Scenario, fmu_step: Option<f64>) -> Result<(), SspError> {
    let f = &scenario.file;
    // An SSP 1.0 DefaultExperiment has no step: a tool takes the FMUs' (the smallest of their
    // DefaultExperiment stepSize, as the Rust runner does).
    if fmu_step != Some(f.step) {
        return Err(SspError::Scenario(format!(
            "`step` = {} s: an SSP carries no communication step, and the FMUs' DefaultExperiment \
             stepSize is {}: allowed that step",
            f.step,
            fmu_step.map_or("not given".to_string(), |h| format!("{h} s"))
        )));
    }
    if scenario.allocation_override() == Some(2) && f.k_ext_delay != 0.0 {
        return Err(SspError::Scenario(format!(
            "`k_ext_delay` = {} s with allocation = 2: the archive connects the plant's k_true to \
             the controller's k_ext directly, no FMU delays it: allowed 0",
            f.k_ext_delay
        )));
    }
    if let Some(v) = f.parameters.get("attitude_input") {
        if *v != StartValue::Integer(0) {
            return Err(SspError::Scenario(format!(
                "`parameters.attitude_input` = {v}: QuadrotorPlant.fmu gives the attitude as Euler \
                 angles, no quaternion for the controller's q.* inputs: allowed 0"
            )));
        }
    }
    Ok(())
}

/// Writes the closed loop of `scenario` as an SSP: the controller, plant and reference FMUs
/// of `fmu_dir` (`FtStaController.fmu`, `QuadrotorPlant.fmu`, `Reference.fmu`) in that order —
/// the Gauss–Seidel order of the built-in run — with every controller input connected (the
/// measured state and rotor speeds from the plant, `k_ext` from the plant's `k_true`, the
/// references from the reference FMU), the rotor commands to the plant, and the scenario as
/// the parameter set.
pub fn write_scenario_archive(
    scenario: &Scenario,
    fmu_dir: &Path,
    out: &Path,
) -> Result<(), SspError> {
    let mut units: Vec<UnitExponents> = Vec::new();
    let mut describe = |file: &str| -> Result<(PathBuf, Vec<VariableSpec>), SspError> {
        let path = fmu_dir.join(file);
        let (vars, us) = describe_fmu(&path)?;
        for u in us {
            if !units.iter().any(|(n, _)| *n == u.0) {
                units.push(u);
            }
        }
        Ok((path, vars))
    };
    let fmu_step = ["FtStaController.fmu", "QuadrotorPlant.fmu", "Reference.fmu"]
        .iter()
        .map(|f| default_step(&fmu_dir.join(f)))
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .flatten()
        .reduce(f64::min);
    check_expressible(scenario, fmu_step)?;
    let (controller_fmu, controller_vars) = describe("FtStaController.fmu")?;
    let (plant_fmu, plant_vars) = describe("QuadrotorPlant.fmu")?;
    let (reference_fmu, reference_vars) = describe("Reference.fmu")?;

    let controller_params: Vec<(String, StartValue)> = scenario
        .file
        .parameters
        .iter()
        .map(|(n, v)| (n.clone(), *v))
        .collect();
    let controller_params = typed_parameters(CONTROLLER, &controller_vars, controller_params)?;
    let plant_params = plant_parameters(
        &scenario.file.plant,
        &scenario.file.initial_state,
        scenario.file.seed,
    )?;
    let plant_params = typed_parameters(PLANT, &plant_vars, plant_params)?;
    let mut reference_params = Vec::new();
    // The attitude-loop references, then the horizontal position ones (Reference.fmu's channels
    // in table order).
    for (r, name) in scenario
        .references
        .iter()
        .chain(&scenario.horizontal)
        .zip(fmu_reference::CHANNEL_NAMES)
    {
        reference_params.extend(reference_parameters(r, name)?);
    }
    let reference_params = typed_parameters(REFERENCE, &reference_vars, reference_params)?;

    let components = [
        ComponentSpec {
            name: CONTROLLER,
            fmu: controller_fmu,
            variables: controller_vars,
            parameters: controller_params,
        },
        ComponentSpec {
            name: PLANT,
            fmu: plant_fmu,
            variables: plant_vars,
            parameters: plant_params,
        },
        ComponentSpec {
            name: REFERENCE,
            fmu: reference_fmu,
            variables: reference_vars,
            parameters: reference_params,
        },
    ];
    let renames = [
        ("k_ext[1]", "k_true[1]"),
        ("k_ext[2]", "k_true[2]"),
        ("k_ext[3]", "k_true[3]"),
        ("k_ext[4]", "k_true[4]"),
    ];
    let connections = connections_by_name(&components, &renames)?;
    let description = scenario
        .file
        .description
        .clone()
        .unwrap_or_else(|| scenario.name.clone());
    write_archive(
        out,
        &archive_name(scenario),
        &description,
        scenario.file.duration,
        &components,
        &connections,
        &units,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_export::{Causality, Value};
    use quadrotor_plant::{FaultEvent, FaultKind};

    /// The FMU table's parameter of that name, with its FMI type; `None` when the table has no
    /// parameter of that name.
    fn table_type<M>(table: &[fmi2_export::Variable<M>], name: &str) -> Option<VarType> {
        table
            .iter()
            .find(|v| v.name == name && v.causality == Causality::Parameter)
            .map(|v| match v.value {
                Value::Real { .. } => VarType::Real,
                Value::Integer { .. } => VarType::Integer,
                Value::Boolean { .. } => VarType::Boolean,
            })
    }

    /// Each written name is a parameter of the table, of the type of the value written.
    fn assert_in_table<M>(table: &[fmi2_export::Variable<M>], params: &[(String, StartValue)]) {
        for (name, v) in params {
            let written = match v {
                StartValue::Real(_) => VarType::Real,
                StartValue::Integer(_) => VarType::Integer,
                StartValue::Boolean(_) => VarType::Boolean,
            };
            assert_eq!(table_type(table, name), Some(written), "`{name}` = {v}");
        }
    }

    /// A plant configuration that uses every option the plant FMU holds: the first-order motor,
    /// every fault slot (with and without a level), the ground.
    fn every_option() -> PlantConfig {
        let mut c = PlantConfig {
            motor: MotorModel::FirstOrder {
                time_constant: 0.03,
                time_constant_down: Some(0.05),
                slew_limit: Some(1e4),
            },
            ground: true,
            ..PlantConfig::default()
        };
        let kinds = [
            FaultKind::Thrust,
            FaultKind::Speed,
            FaultKind::Stuck,
            FaultKind::Loss,
        ];
        c.faults = (1..=PLANT_FAULT_SLOTS)
            .map(|rotor| {
                let kind = kinds[(rotor - 1) % kinds.len()];
                FaultEvent {
                    time: rotor as f64,
                    rotor,
                    kind,
                    level: kind.uses_level().then_some(0.5),
                }
            })
            .collect();
        c
    }

    #[test]
    fn every_plant_name_written_is_a_parameter_of_the_plant_fmu_table() {
        for config in [PlantConfig::default(), every_option()] {
            let params = plant_parameters(&config, &InitialState::default(), 7).unwrap();
            assert_in_table(&fmu_plant::VARIABLES, &params);
        }
    }

    #[test]
    fn the_plant_fmu_parameters_the_writer_leaves_out_are_the_run_options() {
        // The writer names every parameter the scenario decides; what it leaves at the FMU's
        // start value is the choice of integrator, which `rapier-plant ssp` makes per run, and
        // the level of the stuck and loss faults (slots 3 and 4 here), which use none.
        let params = plant_parameters(&every_option(), &InitialState::default(), 7).unwrap();
        let missing: Vec<&str> = fmu_plant::VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
            .map(|v| v.name)
            .filter(|n| !params.iter().any(|(p, _)| p == n))
            .collect();
        assert_eq!(missing, ["fault[3].level", "fault[4].level", "plant"]);
    }

    #[test]
    fn the_fault_and_motor_codes_read_back_as_the_written_configuration() {
        // The plant FMU's own reading of its parameters (its parameter struct and
        // `plant_config`) gives back the motor model and fault kinds the writer encoded.
        let config = every_option();
        let params = plant_parameters(&config, &InitialState::default(), 7).unwrap();
        let get = |name: &str| params.iter().find(|(n, _)| n == name).map(|(_, v)| *v);
        let int = |name: &str| match get(name) {
            Some(StartValue::Integer(i)) => i32::try_from(i).unwrap(),
            other => panic!("`{name}`: {other:?}"),
        };
        let real = |name: &str| match get(name) {
            Some(StartValue::Real(v)) => v,
            _ => 0.0,
        };
        let mut faults = [fmu_plant::model::FaultSlot::default(); PLANT_FAULT_SLOTS];
        for (i, slot) in faults.iter_mut().enumerate() {
            let n = i + 1;
            slot.rotor = int(&format!("fault[{n}].rotor"));
            slot.time = real(&format!("fault[{n}].time"));
            slot.kind = int(&format!("fault[{n}].kind"));
            slot.level = real(&format!("fault[{n}].level"));
        }
        let p = fmu_plant::PlantParameters {
            motor_kind: int("motor.kind"),
            motor_time_constant: real("motor.time_constant"),
            faults,
            ..Default::default()
        };
        let back = p.plant_config().unwrap();
        assert!(matches!(back.motor, MotorModel::FirstOrder { .. }));
        let kinds: Vec<FaultKind> = back.faults.iter().map(|f| f.kind).collect();
        let written: Vec<FaultKind> = config.faults.iter().map(|f| f.kind).collect();
        assert_eq!(kinds, written);
    }

    #[test]
    fn every_reference_name_written_is_a_parameter_of_the_reference_fmu_table() {
        let table_len = REFERENCE_TABLE_POINTS;
        let references = [
            Reference::Constant(1.0),
            Reference::Step {
                from: 0.0,
                to: 1.0,
                time: 2.0,
            },
            Reference::Sine {
                amplitude: 1.0,
                omega: 2.0,
                phase: 0.5,
                offset: 0.1,
            },
            Reference::Table {
                t: (0..table_len).map(|k| k as f64).collect(),
                v: vec![0.5; table_len],
            },
        ];
        for channel in fmu_reference::CHANNEL_NAMES {
            for r in &references {
                let params = reference_parameters(r, channel).unwrap();
                assert_in_table(&fmu_reference::VARIABLES, &params);
            }
        }
    }
}
