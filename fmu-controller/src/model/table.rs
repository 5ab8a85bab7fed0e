//! The controller FMU's variable table: the one source of its model description, value
//! references and interface documentation, and the blocks of the FMI layer's bulk path.

use super::*;
use fmi2_export::variables;

/// Units with their SI base-unit exponents.
pub static UNITS: &[Unit] = &[
    Unit::new("m", 0, 1, 0, 0),
    Unit::new("m/s", 0, 1, -1, 0),
    Unit::new("m/s2", 0, 1, -2, 0),
    Unit::new("m/s3", 0, 1, -3, 0),
    Unit::new("rad", 0, 0, 0, 1),
    Unit::new("rad/s", 0, 0, -1, 1),
    Unit::new("rad/s2", 0, 0, -2, 1),
    Unit::new("rad/s3", 0, 0, -3, 1),
    Unit::new("1", 0, 0, 0, 0),
    Unit::new("1/s", 0, 0, -1, 0),
    Unit::new("1/s2", 0, 0, -2, 0),
    Unit::new("1/s3", 0, 0, -3, 0),
    // Yaw damping: torque per body rate, N·m/(rad/s).
    Unit::new("N.m.s", 1, 2, -1, 0),
    Unit::new("s", 0, 0, 1, 0),
    Unit::new("kg", 1, 0, 0, 0),
    Unit::new("kg.m2", 1, 2, 0, 0),
    Unit::new("N", 1, 1, -2, 0),
    Unit::new("N.m", 1, 2, -2, 0),
    // N/(rad/s)² = kg·m·s⁻²·s²·rad⁻².
    Unit::new("N.s2/rad2", 1, 1, 0, -2),
    // N·m/(rad/s)².
    Unit::new("N.m.s2/rad2", 1, 2, 0, -2),
];

type M = FtStaController;

macro_rules! input {
    // A row of the input block: stored in `input_block[$index]` too (see `REAL_BLOCKS`).
    ($name:literal, $unit:literal, $desc:literal, $index:literal => $($path:tt)+) => {
        Variable::<M>::real($name, $desc, Causality::Input, Variability::Continuous, $unit,
            RealRange::FINITE, |m| m.inputs.$($path)+,
            Some(|m, v| { m.inputs.$($path)+ = v; m.input_block[$index] = v; m.input_changed(); }))
    };
}

macro_rules! real_parameter {
    ($name:literal, $unit:literal, $var:ident, $range:expr, $desc:literal, $($path:tt)+) => {
        Variable::<M>::real($name, $desc, Causality::Parameter, Variability::$var, $unit, $range,
            |m| m.config.$($path)+, Some(|m, v| { m.config.$($path)+ = v; m.parameter_changed(); }))
    };
}

macro_rules! int_parameter {
    ($name:literal, $var:ident, $min:expr, $max:expr, $even:expr, $desc:literal, $field:ident) => {
        Variable::<M>::integer(
            $name,
            $desc,
            Causality::Parameter,
            Variability::$var,
            IntRange {
                min: $min,
                max: $max,
                even: $even,
            },
            |m| m.config.$field,
            Some(|m, v| {
                m.config.$field = v;
                m.parameter_changed();
            }),
        )
    };
}

macro_rules! output {
    ($name:literal, $unit:literal, $desc:literal, $deps:expr, $($path:tt)+) => {
        Variable::<M>::real($name, $desc, Causality::Output, Variability::Discrete, $unit,
            RealRange::FINITE, |m| m.outputs.$($path)+, None).depending_on($deps)
    };
}

macro_rules! horizontal_input {
    ($name:literal, $unit:literal, $desc:literal, $index:literal => $($path:tt)+) => {
        Variable::<M>::real($name, $desc, Causality::Input, Variability::Continuous, $unit,
            RealRange::FINITE, |m| m.horizontal.$($path)+, Some(|m, v| {
                m.horizontal.$($path)+ = v; m.horizontal_block[$index] = v; m.input_changed();
            }))
    };
}

macro_rules! quaternion_input {
    ($name:literal, $desc:literal, $index:literal) => {
        Variable::<M>::real(
            $name,
            $desc,
            Causality::Input,
            Variability::Continuous,
            "1",
            RealRange::FINITE,
            |m| m.quaternion[$index],
            Some(|m, v| {
                m.quaternion[$index] = v;
                m.input_changed();
            }),
        )
    };
}

macro_rules! int_output {
    ($name:literal, $min:expr, $max:expr, $desc:literal, $get:expr) => {
        Variable::<M>::integer(
            $name,
            $desc,
            Causality::Output,
            Variability::Discrete,
            IntRange::between($min, $max),
            $get,
            None,
        )
        .depending_on(COMMAND)
    };
}

/// Knowns the rotor command (and U, saturation, mode and lost rotor) does not depend on before
/// the first step, as the model's tests observe: the estimator's settings (its state is at rest:
/// k = 1 whatever they are), those of the lag compensation, the filters and the detector, the
/// noise levels and `tuning`, and the loss mode's altitude integral gain. Every other input and
/// parameter is a dependency ([`COMMAND_DEPENDENCIES`]).
const NOT_COMMAND_DEPENDENCIES: &[&str] = &[
    "estimator.time_constant",
    "estimator.min_command_speed",
    "estimator.activation_threshold",
    "estimator.motor_time_constant",
    "actuator.response_time",
    "actuator.spin_up_compensation",
    "actuator.delay_steps",
    "actuator.speed_observer_time_constant",
    "filter.attitude_time_constant",
    "filter.position_time_constant",
    "filter.velocity_time_constant",
    "estimator.activation_hysteresis",
    "total_loss.ki_z",
    "detector.enable",
    "detector.threshold",
    "detector.time_constant",
    "detector.min_rotor_speed",
    "tuning",
    "noise.attitude",
    "noise.body_rates",
    "noise.position",
    "noise.velocity",
    "noise.rotor_speed",
];

/// The dependencies of an output row that the rotor command determines: [`VARIABLES`] fills in
/// [`COMMAND_DEPENDENCIES`] for every output row that names none.
const COMMAND: &[&str] = &[];

/// Knowns that the rotor command depends on before the first step, in table order.
static COMMAND_DEPENDENCIES: [&str;
    variables::dependency_count(&ROWS, true, NOT_COMMAND_DEPENDENCIES)] =
    variables::dependency_names(&ROWS, true, NOT_COMMAND_DEPENDENCIES);

/// The rows stored as plain arrays too, for the FMI layer's bulk path: the 32 inputs a host sets
/// every step, the 16 Real outputs it reads, and the 6 position references. (The layer checks
/// each block against the table and ignores one that does not fit; the model's tests check
/// that none is ignored and that each reads and writes the rows' storage.)
pub(super) static REAL_BLOCKS: &[RealBlock<M>] = &[
    RealBlock {
        first: 0,
        len: INPUT_BLOCK_LEN as u32,
        values: |m| &m.input_block,
        values_mut: Some(|m| &mut m.input_block),
        changed: M::inputs_from_block,
    },
    RealBlock::outputs(OUTPUT_BLOCK_FIRST, OUTPUT_BLOCK_LEN as u32, |m| {
        &m.output_block
    }),
    RealBlock {
        first: HORIZONTAL_BLOCK_FIRST,
        len: 6,
        values: |m| &m.horizontal_block,
        values_mut: Some(|m| &mut m.horizontal_block),
        changed: M::horizontal_from_block,
    },
];

/// Rows in the table.
const TABLE_LEN: usize = 125;

/// The table without the command outputs' initial dependencies (filled in by [`VARIABLES`]).
const ROWS: [Variable<M>; TABLE_LEN] = [
    input!("x", "m", "Position x, world frame (z up); used by the position loop (outer_loop = 1) and the loss modes", 0 => measurements.position[0]),
    input!("y", "m", "Position y, world frame (z up); used by the position loop (outer_loop = 1) and the loss modes", 1 => measurements.position[1]),
    input!("z", "m", "Position z (altitude), world frame (z up)", 2 => measurements.position[2]),
    input!("vx", "m/s", "Velocity x, world frame; used by the position loop (outer_loop = 1) and the loss modes", 3 => measurements.velocity[0]),
    input!("vy", "m/s", "Velocity y, world frame; used by the position loop (outer_loop = 1) and the loss modes", 4 => measurements.velocity[1]),
    input!("vz", "m/s", "Velocity z, world frame (z up)", 5 => measurements.velocity[2]),
    input!("phi", "rad", "Roll angle, ZYX Euler angles of eq. (1)", 6 => measurements.euler[0]),
    input!("theta", "rad", "Pitch angle, ZYX Euler angles of eq. (1)", 7 => measurements.euler[1]),
    input!("psi", "rad", "Yaw angle, ZYX Euler angles of eq. (1)", 8 => measurements.euler[2]),
    input!("p", "rad/s", "Angular velocity about body x (forward), body frame, as a gyro measures it", 9 => measurements.body_rates[0]),
    input!("q", "rad/s", "Angular velocity about body y (left), body frame, as a gyro measures it", 10 => measurements.body_rates[1]),
    input!("r", "rad/s", "Angular velocity about body z (up), body frame, as a gyro measures it", 11 => measurements.body_rates[2]),
    input!("omega_meas[1]", "rad/s", "Measured speed of rotor 1 (numbering of eq. (6))", 12 => measurements.rotor_speeds[0]),
    input!("omega_meas[2]", "rad/s", "Measured speed of rotor 2 (numbering of eq. (6))", 13 => measurements.rotor_speeds[1]),
    input!("omega_meas[3]", "rad/s", "Measured speed of rotor 3 (numbering of eq. (6))", 14 => measurements.rotor_speeds[2]),
    input!("omega_meas[4]", "rad/s", "Measured speed of rotor 4 (numbering of eq. (6))", 15 => measurements.rotor_speeds[3]),
    input!("ref.z", "m", "Altitude reference z_d, world frame (z up)", 16 => reference.value[0]),
    input!("ref.phi", "rad", "Roll reference phi_d", 17 => reference.value[1]),
    input!("ref.theta", "rad", "Pitch reference theta_d", 18 => reference.value[2]),
    input!("ref.psi", "rad", "Yaw reference psi_d", 19 => reference.value[3]),
    input!("ref.z_dot", "m/s", "First time derivative of ref.z", 20 => reference.rate[0]),
    input!("ref.phi_dot", "rad/s", "First time derivative of ref.phi", 21 => reference.rate[1]),
    input!("ref.theta_dot", "rad/s", "First time derivative of ref.theta", 22 => reference.rate[2]),
    input!("ref.psi_dot", "rad/s", "First time derivative of ref.psi", 23 => reference.rate[3]),
    input!("ref.z_ddot", "m/s2", "Second time derivative of ref.z", 24 => reference.accel[0]),
    input!("ref.phi_ddot", "rad/s2", "Second time derivative of ref.phi", 25 => reference.accel[1]),
    input!("ref.theta_ddot", "rad/s2", "Second time derivative of ref.theta", 26 => reference.accel[2]),
    input!("ref.psi_ddot", "rad/s2", "Second time derivative of ref.psi", 27 => reference.accel[3]),
    input!("k_ext[1]", "1", "Thrust effectiveness of rotor 1 supplied from outside, used when allocation = 2 (clamped to [0, 1])", 28 => k_ext[0]),
    input!("k_ext[2]", "1", "Thrust effectiveness of rotor 2 supplied from outside, used when allocation = 2 (clamped to [0, 1])", 29 => k_ext[1]),
    input!("k_ext[3]", "1", "Thrust effectiveness of rotor 3 supplied from outside, used when allocation = 2 (clamped to [0, 1])", 30 => k_ext[2]),
    input!("k_ext[4]", "1", "Thrust effectiveness of rotor 4 supplied from outside, used when allocation = 2 (clamped to [0, 1])", 31 => k_ext[3]),
    output!("omega_cmd[1]", "rad/s", "Speed command of rotor 1, within [0, omega_max], held over the step", COMMAND, omega_cmd[0]),
    output!("omega_cmd[2]", "rad/s", "Speed command of rotor 2, within [0, omega_max], held over the step", COMMAND, omega_cmd[1]),
    output!("omega_cmd[3]", "rad/s", "Speed command of rotor 3, within [0, omega_max], held over the step", COMMAND, omega_cmd[2]),
    output!("omega_cmd[4]", "rad/s", "Speed command of rotor 4, within [0, omega_max], held over the step", COMMAND, omega_cmd[3]),
    output!("u.thrust", "N", "Total thrust U1 (along body z) that the commanded rotor speeds produce with the effectiveness in use", COMMAND, u[0]),
    output!("u.tau_phi", "N.m", "Roll torque U2 (about body x) that the commanded rotor speeds produce with the effectiveness in use", COMMAND, u[1]),
    output!("u.tau_theta", "N.m", "Pitch torque U3 (about body y) that the commanded rotor speeds produce with the effectiveness in use", COMMAND, u[2]),
    output!("u.tau_psi", "N.m", "Yaw torque U4 (about body z) that the commanded rotor speeds produce with the effectiveness in use", COMMAND, u[3]),
    output!("s.z", "m/s", "Sliding variable of the altitude channel, eq. (13): s = de/dt + lambda e, e = z - z_d", &["z", "vz", "ref.z", "ref.z_dot", "gains.z.lambda", "total_loss.rotor", "total_loss.yaw_damping"], s[0]),
    output!("s.phi", "rad/s", "Sliding variable of the roll channel, eq. (13), with Euler rates from p, q, r", &["attitude_input", "q.w", "q.x", "q.y", "q.z", "phi", "theta", "p", "q", "r", "ref.phi", "ref.phi_dot", "gains.phi.lambda", "gravity", "outer_loop", "position.kd", "position.kp", "psi", "ref.psi_dot", "ref.x", "ref.x_ddot", "ref.x_dot", "ref.y", "ref.y_ddot", "ref.y_dot", "ref.z_ddot", "total_loss.rotor", "total_loss.yaw_damping", "vx", "vy", "x", "y", "position.ki", "position.max_tilt"], s[1]),
    output!("s.theta", "rad/s", "Sliding variable of the pitch channel, eq. (13), with Euler rates from p, q, r", &["attitude_input", "q.w", "q.x", "q.y", "q.z", "phi", "theta", "q", "r", "ref.theta", "ref.theta_dot", "gains.theta.lambda", "gravity", "outer_loop", "position.kd", "position.kp", "psi", "ref.psi_dot", "ref.x", "ref.x_ddot", "ref.x_dot", "ref.z_ddot", "total_loss.rotor", "total_loss.yaw_damping", "vx", "x", "position.ki", "position.max_tilt", "ref.y", "ref.y_ddot", "ref.y_dot", "vy", "y"], s[2]),
    output!("s.psi", "rad/s", "Sliding variable of the yaw channel, eq. (13), with Euler rates from p, q, r", &["attitude_input", "q.w", "q.x", "q.y", "q.z", "phi", "theta", "psi", "q", "r", "ref.psi", "ref.psi_dot", "gains.psi.lambda", "total_loss.rotor", "total_loss.yaw_damping"], s[3]),
    output!("k_est[1]", "1", "Thrust effectiveness of rotor 1 the allocator is using", &["allocation", "k_ext[1]", "total_loss.rotor", "total_loss.yaw_damping"], k_est[0]),
    output!("k_est[2]", "1", "Thrust effectiveness of rotor 2 the allocator is using", &["allocation", "k_ext[2]", "total_loss.rotor"], k_est[1]),
    output!("k_est[3]", "1", "Thrust effectiveness of rotor 3 the allocator is using", &["allocation", "k_ext[3]", "total_loss.rotor"], k_est[2]),
    output!("k_est[4]", "1", "Thrust effectiveness of rotor 4 the allocator is using", &["allocation", "k_ext[4]", "total_loss.rotor", "total_loss.threshold", "total_loss.yaw_damping"], k_est[3]),
    Variable::<M> {
        name: "saturated",
        description: "A rotor speed limit was hit, or an axis was given up, in the last step",
        causality: Causality::Output,
        variability: Variability::Discrete,
        value: Value::Boolean {
            get: |m| m.outputs.saturated,
            set: None,
        },
        initial_dependencies: COMMAND,
    },
    real_parameter!("mass", "kg", Fixed, RealRange::POSITIVE, "Total mass m (Table 1)", params.mass),
    real_parameter!("arm_length", "m", Fixed, RealRange::POSITIVE, "Distance l from the centre of mass to each rotor axis (Table 1)", params.arm_length),
    real_parameter!("rotor_inertia", "kg.m2", Fixed, RealRange::NON_NEGATIVE, "Moment of inertia J_R of one rotor about its spin axis (Table 1)", params.rotor_inertia),
    real_parameter!("inertia_x", "kg.m2", Fixed, RealRange::POSITIVE, "Principal moment of inertia I_x about body x (Table 1)", params.inertia_x),
    real_parameter!("inertia_y", "kg.m2", Fixed, RealRange::POSITIVE, "Principal moment of inertia I_y about body y (Table 1)", params.inertia_y),
    real_parameter!("inertia_z", "kg.m2", Fixed, RealRange::POSITIVE, "Principal moment of inertia I_z about body z (Table 1)", params.inertia_z),
    real_parameter!("thrust_coefficient", "N.s2/rad2", Fixed, RealRange::POSITIVE, "Thrust coefficient K_f: rotor thrust = K_f omega^2 (Table 1)", params.thrust_coefficient),
    real_parameter!("drag_coefficient", "N.m.s2/rad2", Fixed, RealRange::POSITIVE, "Drag-torque coefficient K_m: reaction torque = K_m omega^2 (Table 1)", params.drag_coefficient),
    real_parameter!("omega_max", "rad/s", Fixed, RealRange::POSITIVE, "Maximum rotor speed Omega_max (Table 1)", params.omega_max),
    real_parameter!("gravity", "m/s2", Fixed, RealRange::POSITIVE, "Gravitational acceleration g, along -z of the world frame", params.gravity),
    int_parameter!("switching", Fixed, 0, 2, false, "Switching law: 0 = sign, eqs. (20)-(23); 1 = continuous function, eq. (24); 2 = super-twisting, eqs. (26)-(29)", switching),
    int_parameter!("allocation", Tunable, 0, 2, false, "Rotor effectiveness used by the allocator: 0 = nominal (k = 1); 1 = estimated from commanded vs measured rotor speed, eqs. (30)-(33); 2 = k_ext", allocation),
    int_parameter!("continuous_exponent", Fixed, 2, 64, true, "Even exponent n of the continuous function of eq. (24) (switching = 1)", continuous_exponent),
    real_parameter!("boundary_layer", "", Fixed, RealRange::open(0.0, 1e6), "Width w of the continuous law (switching = 1): |s| at which fun(s/w) reaches +-1, in the channel's units of s (m/s or rad/s)", boundary_layer),
    real_parameter!("gains.z.lambda", "1/s", Tunable, RealRange::open(0.0, 1e6), "Sliding-surface slope lambda of the altitude channel", gains.z.lambda),
    real_parameter!("gains.z.k", "m/s3", Tunable, RealRange::closed(0.0, 1e9), "Switching gain k of the altitude channel: bound on the disturbance rate for super-twisting (m/s3; alpha = 1.5 sqrt(k), beta = 1.1 k), on the disturbance for sign/continuous (m/s2)", gains.z.k),
    real_parameter!("gains.phi.lambda", "1/s", Tunable, RealRange::open(0.0, 1e6), "Sliding-surface slope lambda of the roll channel", gains.phi.lambda),
    real_parameter!("gains.phi.k", "rad/s3", Tunable, RealRange::closed(0.0, 1e9), "Switching gain k of the roll channel (rad/s3 for super-twisting, rad/s2 for sign/continuous)", gains.phi.k),
    real_parameter!("gains.theta.lambda", "1/s", Tunable, RealRange::open(0.0, 1e6), "Sliding-surface slope lambda of the pitch channel", gains.theta.lambda),
    real_parameter!("gains.theta.k", "rad/s3", Tunable, RealRange::closed(0.0, 1e9), "Switching gain k of the pitch channel (rad/s3 for super-twisting, rad/s2 for sign/continuous)", gains.theta.k),
    real_parameter!("gains.psi.lambda", "1/s", Tunable, RealRange::open(0.0, 1e6), "Sliding-surface slope lambda of the yaw channel", gains.psi.lambda),
    real_parameter!("gains.psi.k", "rad/s3", Tunable, RealRange::closed(0.0, 1e9), "Switching gain k of the yaw channel (rad/s3 for super-twisting, rad/s2 for sign/continuous)", gains.psi.k),
    real_parameter!("estimator.time_constant", "s", Tunable, RealRange::open(0.0, 1e6), "Time constant of the first-order low-pass on (omega_meas/omega_cmd)^2 of the effectiveness estimator", estimator.time_constant),
    real_parameter!("estimator.min_command_speed", "rad/s", Tunable, RealRange::closed(0.0, 1e6), "Commanded rotor speed below which the estimate of that rotor is held", estimator.min_command_speed),
    real_parameter!("estimator.activation_threshold", "1", Tunable, RealRange::closed(0.0, 1.0), "Estimated loss 1 - k below which a rotor is taken as healthy (k = 1)", estimator.activation_threshold),
    real_parameter!("estimator.motor_time_constant", "s", Tunable, RealRange::closed(0.0, 1e3), "Time constant of the motors' first-order response assumed by the estimator (0 = ideal motors, the paper): the measured speed is compared with the speed a healthy motor would have reached, so motor lag is not read as a loss; also the motor model of the lag compensation (actuator.*)", estimator.motor_time_constant),
    // Realistic vehicle: actuator-aware shaping, noise-aware filters, estimator hysteresis (all
    // off by default; derivation in the crate docs of ftsta_control, "Realistic actuators and
    // measurements").
    real_parameter!("actuator.response_time", "s", Tunable, RealRange::closed(0.0, 1e3), "Lag compensation: response time T_c asked of the rotor speeds (thrust, roll, pitch modes); the command gain is estimator.motor_time_constant / T_c. 0 = off (the paper)", actuator.response_time),
    int_parameter!("actuator.spin_up_compensation", Tunable, 0, 1, false, "Lag compensation of the yaw mode: 1 = drive it with T_z = J_R/(2 K_m omega) so that spin-up torque plus drag torque is the requested yaw torque; 0 = the same gain as the other modes", spin_up_compensation),
    int_parameter!("actuator.delay_steps", Tunable, 0, 1, false, "Communication steps between the sample and the command taking effect, assumed by the lag compensation and the estimator (0 = none, the paper)", delay_steps),
    real_parameter!("actuator.speed_observer_time_constant", "s", Tunable, RealRange::closed(0.0, 1e3), "Time constant with which the lag compensation's motor model is pulled toward omega_meas (0 = use omega_meas directly)", actuator.speed_observer_time_constant),
    real_parameter!("filter.attitude_time_constant", "s", Tunable, RealRange::closed(0.0, 1e3), "Crossover time constant of the attitude complementary filter (body rates integrated, corrected toward the measured angles); 0 = measured angles used directly (the paper)", filter.attitude_time_constant),
    real_parameter!("filter.position_time_constant", "s", Tunable, RealRange::closed(0.0, 1e3), "Crossover time constant of the position complementary filter (velocity integrated, corrected toward the measured position); 0 = off", filter.position_time_constant),
    real_parameter!("filter.velocity_time_constant", "s", Tunable, RealRange::closed(0.0, 1e3), "1/omega_n of the observer of velocity and body rates driven by the predicted rotor forces and torques, with a bias state for model error; 0 = off", filter.velocity_time_constant),
    real_parameter!("estimator.activation_hysteresis", "1", Tunable, RealRange::closed(0.0, 1.0), "A rotor taken as faulty returns to k = 1 only when its estimated loss falls below activation_threshold minus this (0 = no hysteresis; at or above activation_threshold a faulty rotor stays faulty)", estimator.activation_hysteresis),
    // ---- Position control and flight after the loss of a rotor (appended: value references
    // of the rows above are unchanged).
    horizontal_input!("ref.x", "m", "Position reference x_d, world frame (used when outer_loop = 1, and by the loss modes)", 0 => value[0]),
    horizontal_input!("ref.y", "m", "Position reference y_d, world frame (used when outer_loop = 1, and by the loss modes)", 1 => value[1]),
    horizontal_input!("ref.x_dot", "m/s", "First time derivative of ref.x", 2 => rate[0]),
    horizontal_input!("ref.y_dot", "m/s", "First time derivative of ref.y", 3 => rate[1]),
    horizontal_input!("ref.x_ddot", "m/s2", "Second time derivative of ref.x", 4 => accel[0]),
    horizontal_input!("ref.y_ddot", "m/s2", "Second time derivative of ref.y", 5 => accel[1]),
    int_parameter!("outer_loop", Tunable, 0, 1, false, "Source of the roll/pitch references: 0 = the inputs ref.phi, ref.theta (the paper); 1 = a position loop on ref.x, ref.y (yaw reference still ref.psi)", outer_loop),
    real_parameter!("position.kp", "1/s2", Tunable, RealRange::closed(0.0, 1e4), "Stiffness k_p of the horizontal position loop (outer_loop = 1)", supervisor.position.kp),
    real_parameter!("position.kd", "1/s", Tunable, RealRange::closed(0.0, 1e4), "Damping k_d of the horizontal position loop (outer_loop = 1)", supervisor.position.kd),
    real_parameter!("position.ki", "1/s3", Tunable, RealRange::closed(0.0, 1e4), "Integral gain k_i of the horizontal position loop (outer_loop = 1)", supervisor.position.ki),
    real_parameter!("position.max_tilt", "rad", Tunable, RealRange::open(0.0, 1.5), "Largest tilt of the thrust direction the position loop asks for", supervisor.position.max_tilt),
    int_parameter!("total_loss.rotor", Tunable, -1, 4, false, "Loss of a rotor: -1 = never leave the normal mode; 0 = enter the relaxed-hover mode automatically when a rotor's effectiveness in use (estimated with allocation = 1, k_ext with allocation = 2) falls below total_loss.threshold; 1..4 = take that rotor as lost from the first step", loss_entry),
    real_parameter!("total_loss.threshold", "1", Tunable, RealRange::closed(0.0, 1.0), "Thrust effectiveness below which a rotor counts as lost (total_loss.rotor = 0)", supervisor.loss_threshold),
    real_parameter!("total_loss.tilt", "rad", Tunable, RealRange::closed(0.0, 0.6), "Tilt of the spin axis from body z at the nominal spin, relaxed-hover mode", supervisor.relaxed.tilt),
    real_parameter!("total_loss.yaw_damping", "N.m.s", Tunable, RealRange::closed(0.0, 1.0), "Aerodynamic yaw damping assumed by the relaxed-hover mode (sets the nominal spin of the tilt schedule)", supervisor.relaxed.yaw_damping),
    real_parameter!("total_loss.spin_fraction", "1", Tunable, RealRange::open(0.0, 1e3), "Fraction of the nominal spin at which the full tilt is scheduled (and mode 1 becomes 2)", supervisor.relaxed.spin_fraction),
    real_parameter!("total_loss.max_tilt_factor", "1", Tunable, RealRange::closed(1.0, 5.0), "Upper bound of the tilt schedule factor: a faster spin tilts the axis up to this multiple of total_loss.tilt", supervisor.relaxed.max_tilt_factor),
    real_parameter!("total_loss.axis_gain", "1/s", Tunable, RealRange::open(0.0, 1e4), "Gain of the spin-axis direction loop, relaxed-hover mode", supervisor.relaxed.axis_gain),
    real_parameter!("total_loss.rate_gain", "1/s", Tunable, RealRange::open(0.0, 1e4), "Gain of the roll/pitch-rate loop, relaxed-hover mode", supervisor.relaxed.rate_gain),
    real_parameter!("total_loss.kp_xy", "1/s2", Tunable, RealRange::closed(0.0, 1e4), "Horizontal position stiffness, relaxed-hover mode", supervisor.relaxed.kp_xy),
    real_parameter!("total_loss.kd_xy", "1/s", Tunable, RealRange::closed(0.0, 1e4), "Horizontal position damping, relaxed-hover mode", supervisor.relaxed.kd_xy),
    real_parameter!("total_loss.kp_z", "1/s2", Tunable, RealRange::closed(0.0, 1e4), "Altitude stiffness, relaxed-hover mode", supervisor.relaxed.kp_z),
    real_parameter!("total_loss.kd_z", "1/s", Tunable, RealRange::closed(0.0, 1e4), "Altitude damping, relaxed-hover mode", supervisor.relaxed.kd_z),
    real_parameter!("total_loss.ki_z", "1/s3", Tunable, RealRange::closed(0.0, 1e4), "Altitude integral gain, relaxed-hover mode", supervisor.relaxed.ki_z),
    real_parameter!("total_loss.max_horizontal_accel", "m/s2", Tunable, RealRange::open(0.0, 1e3), "Largest horizontal acceleration the relaxed-hover position loop asks for", supervisor.relaxed.max_horizontal_accel),
    int_output!("mode", 0, 3, "Flight mode of the last step: 0 = normal (super-twisting, four rotors); 1 = one rotor lost, spin-up; 2 = one rotor lost, relaxed hover (yaw given up); 3 = two opposing rotors lost, spinning on the live pair (yaw given up; lost_rotor is the first of the pair)", |m| codes::mode_code(m.extra.mode)),
    int_output!("lost_rotor", 0, 4, "Rotor (1..4) the controller takes as lost, 0 if none", |m| m.extra.lost_rotor),
    int_parameter!("detector.enable", Tunable, 0, 1, false, "Thrust-fault detection from the attitude dynamics (allocation = 1): 1 = the measured body rates are compared with the torque the model gives for the measured rotor speeds, and a rotor whose fitted loss reaches detector.threshold gets effectiveness 1 - loss in the allocation and in the total-loss entry (multiplying the speed-based estimate); 0 = off (the paper)", detector_enable),
    real_parameter!("detector.threshold", "1", Tunable, RealRange::closed(0.01, 1.0), "Fitted thrust loss at which the detector takes a rotor as damaged (released below half of it)", detector.threshold),
    real_parameter!("detector.time_constant", "s", Tunable, RealRange::open(0.0, 1e3), "Time constant of the first-order low-pass on the detector's per-sample loss fit", detector.time_constant),
    real_parameter!("detector.min_rotor_speed", "rad/s", Tunable, RealRange::closed(0.0, 1e6), "Below this measured speed a rotor's loss estimate is held (its torque signature is too small to fit)", detector.min_rotor_speed),
    quaternion_input!("q.w", "Attitude quaternion, scalar part (body to world, world z up), used with attitude_input = 1", 0),
    quaternion_input!("q.x", "Attitude quaternion, x component (body to world), used with attitude_input = 1", 1),
    quaternion_input!("q.y", "Attitude quaternion, y component (body to world), used with attitude_input = 1", 2),
    quaternion_input!("q.z", "Attitude quaternion, z component (body to world), used with attitude_input = 1", 3),
    int_parameter!("attitude_input", Tunable, 0, 1, false, "Attitude input: 0 = the ZYX Euler angles phi, theta, psi (the paper); 1 = the quaternion q.* (normalised): the four-rotor law uses its ZYX angles, the total-loss mode its rotation (no yaw wrapping, no singularity at theta = +-90 deg)", attitude_input),
    // Derived settings (tuning = 1): added after every earlier row, so value references stay.
    int_parameter!("tuning", Tunable, 0, 1, false, "Actuator and filter settings: 0 = as set (the defaults switch them off: the paper); 1 = every actuator.*, filter.* setting and estimator.activation_hysteresis left at 0 derived from the vehicle, estimator.motor_time_constant, actuator.delay_steps, the communication step and noise.* (design rule in the documentation); a setting given a non-zero value keeps it; gains.phi.k, gains.theta.k, gains.psi.k left at the paper's 500 are lowered where the noise they pass on would not fit the rotors' headroom; with lagging motors (estimator.motor_time_constant > 0) the loss estimate comes from the regression of the measured speed increments, so a loss present before the first sample is seen within estimator.time_constant", tuning),
    real_parameter!("noise.attitude", "rad", Tunable, RealRange::NON_NEGATIVE, "Standard deviation of the Euler-angle measurement noise, used by the derived settings (tuning = 1)", noise.attitude),
    real_parameter!("noise.body_rates", "rad/s", Tunable, RealRange::NON_NEGATIVE, "Standard deviation of the body-rate measurement noise, used by the derived settings (tuning = 1)", noise.body_rates),
    real_parameter!("noise.position", "m", Tunable, RealRange::NON_NEGATIVE, "Standard deviation of the position measurement noise, used by the derived settings (tuning = 1)", noise.position),
    real_parameter!("noise.velocity", "m/s", Tunable, RealRange::NON_NEGATIVE, "Standard deviation of the velocity measurement noise, used by the derived settings (tuning = 1)", noise.velocity),
    real_parameter!("noise.rotor_speed", "rad/s", Tunable, RealRange::NON_NEGATIVE, "Standard deviation of the rotor-speed measurement noise, used by the derived settings (tuning = 1)", noise.rotor_speed),
];

/// The variable table. Value reference = index.
pub static VARIABLES: [Variable<M>; TABLE_LEN] =
    variables::with_output_dependencies(ROWS, &COMMAND_DEPENDENCIES);
