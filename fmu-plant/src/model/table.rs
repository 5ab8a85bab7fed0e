//! The plant FMU's variable table: the one source of its model description, value references
//! and interface documentation, and the blocks of the FMI layer's bulk path.

use super::*;
use fmi2_export::variables;

type M = QuadrotorPlantModel;

/// The rows a master moves every step, stored as plain arrays too, for the FMI layer's bulk
/// path: the four rotor commands (value references 0..4, the rows' own storage) and the 20 Real
/// outputs. (The layer checks each block against the table and ignores one that does not fit;
/// the model's tests check that none is ignored and that each reads and writes the rows'
/// storage.)
pub(super) static REAL_BLOCKS: &[RealBlock<M>] = &[
    RealBlock {
        first: 0,
        len: 4,
        values: |m| &m.omega_cmd,
        values_mut: Some(|m| &mut m.omega_cmd),
        // The setters only store the command; the step reads it.
        changed: |_| {},
    },
    RealBlock::outputs(OUTPUT_BLOCK_FIRST, OUTPUT_BLOCK_LEN as u32, |m| {
        &m.output_block
    }),
];

macro_rules! output {
    ($name:literal, $unit:literal, $desc:literal, $($path:tt)+) => {
        Variable::<M>::real($name, $desc, Causality::Output, Variability::Continuous, $unit,
            RealRange::FINITE, |m| m.outputs.$($path)+, None)
    };
}

macro_rules! input {
    ($name:literal, $i:literal) => {
        Variable::<M>::real(
            $name,
            concat!(
                "Speed command of rotor ",
                $i,
                " (numbering of eq. (6)), held over the step; limited to [0, omega_max]"
            ),
            Causality::Input,
            Variability::Continuous,
            "rad/s",
            RealRange::FINITE,
            |m| m.omega_cmd[$i - 1],
            Some(|m, v| m.omega_cmd[$i - 1] = v),
        )
    };
}

/// A fixed Real parameter at `m.params.$path`.
macro_rules! real_parameter {
    ($name:expr, $unit:literal, $range:expr, $desc:expr, $($path:tt)+) => {
        Variable::<M>::real($name, $desc, Causality::Parameter, Variability::Fixed, $unit, $range,
            |m| m.params.$($path)+, Some(|m, v| { m.params.$($path)+ = v; m.parameter_changed(); }))
    };
}

/// A fixed Integer parameter in `[min, max]` at `m.params.$path`.
macro_rules! int_parameter {
    ($name:expr, $min:expr, $max:expr, $desc:expr, $($path:tt)+) => {
        Variable::<M>::integer($name, $desc, Causality::Parameter, Variability::Fixed,
            IntRange::between($min, $max),
            |m| m.params.$($path)+, Some(|m, v| { m.params.$($path)+ = v; m.parameter_changed(); }))
    };
}

/// A fixed count parameter in `[$min, $max]` stored as `usize` at `m.params.config.$field`.
macro_rules! count_parameter {
    ($name:literal, $min:expr, $max:expr, $desc:literal, $field:ident) => {
        Variable::<M>::integer(
            $name,
            $desc,
            Causality::Parameter,
            Variability::Fixed,
            IntRange::between($min, $max as i32),
            |m| m.params.config.$field as i32,
            Some(|m, v| {
                // The table's range is checked before this is called: `v` >= $min >= 0.
                m.params.config.$field = v.max($min) as usize;
                m.parameter_changed();
            }),
        )
    };
}

/// One row of fault slot `$n` (1-based, a literal so that the name and description are
/// `concat!`ed at compile time), field `$i` = `$n` − 1 of the parameters.
macro_rules! fault_row {
    (rotor, $n:literal, $i:literal) => {
        int_parameter!(concat!("fault[", $n, "].rotor"), 0, 4,
            concat!("Fault event ", $n,
                ": rotor 1..4 it hits (numbering of eq. (6)); 0 = no event in this slot"),
            faults[$i].rotor)
    };
    (time, $n:literal, $i:literal) => {
        real_parameter!(concat!("fault[", $n, "].time"), "s", ranges::FAULT_TIME,
            concat!("Fault event ", $n,
                ": time at which it starts, counted from the start of the plant"),
            faults[$i].time)
    };
    (kind, $n:literal, $i:literal) => {
        int_parameter!(concat!("fault[", $n, "].kind"), 0, 3,
            concat!("Fault event ", $n, ": 0 thrust (propeller damage: thrust and drag x level, speed as commanded), 1 speed (motor: spins at sqrt(level) x command), 2 stuck (speed frozen), 3 loss (no thrust, speed 0)"),
            faults[$i].kind)
    };
    (level, $n:literal, $i:literal) => {
        real_parameter!(concat!("fault[", $n, "].level"), "1", RealRange::closed(0.0, 1.0),
            concat!("Fault event ", $n, ": thrust effectiveness k left to the rotor (kinds 0 and 1; ignored for stuck and loss)"),
            faults[$i].level)
    };
}

/// The table without the outputs' initial dependencies (filled in by [`VARIABLES`]).
const ROWS: [Variable<M>; TABLE_LEN] = [
        input!("omega_cmd[1]", 1),
        input!("omega_cmd[2]", 2),
        input!("omega_cmd[3]", 3),
        input!("omega_cmd[4]", 4),
        output!("x", "m", "Measured position x, world frame (z up)", measured.position[0]),
        output!("y", "m", "Measured position y, world frame (z up)", measured.position[1]),
        output!("z", "m", "Measured position z (altitude), world frame (z up)", measured.position[2]),
        output!("vx", "m/s", "Measured velocity x, world frame", measured.velocity[0]),
        output!("vy", "m/s", "Measured velocity y, world frame", measured.velocity[1]),
        output!("vz", "m/s", "Measured velocity z, world frame (z up)", measured.velocity[2]),
        output!("phi", "rad", "Measured roll angle, ZYX Euler angles of eq. (1)", measured.euler[0]),
        output!("theta", "rad", "Measured pitch angle, ZYX Euler angles of eq. (1)", measured.euler[1]),
        output!("psi", "rad", "Measured yaw angle, ZYX Euler angles of eq. (1)", measured.euler[2]),
        output!("p", "rad/s", "Measured angular velocity about body x (forward), body frame", measured.body_rates[0]),
        output!("q", "rad/s", "Measured angular velocity about body y (left), body frame", measured.body_rates[1]),
        output!("r", "rad/s", "Measured angular velocity about body z (up), body frame", measured.body_rates[2]),
        output!("omega_meas[1]", "rad/s", "Measured speed of rotor 1 (numbering of eq. (6)), >= 0", measured.rotor_speeds[0]),
        output!("omega_meas[2]", "rad/s", "Measured speed of rotor 2 (numbering of eq. (6)), >= 0", measured.rotor_speeds[1]),
        output!("omega_meas[3]", "rad/s", "Measured speed of rotor 3 (numbering of eq. (6)), >= 0", measured.rotor_speeds[2]),
        output!("omega_meas[4]", "rad/s", "Measured speed of rotor 4 (numbering of eq. (6)), >= 0", measured.rotor_speeds[3]),
        output!("k_true[1]", "1", "True thrust effectiveness of rotor 1 (1 healthy, 0 lost; a stuck rotor reads 1): wire to the controller's k_ext[1] for allocation 2", k_true[0]),
        output!("k_true[2]", "1", "True thrust effectiveness of rotor 2 (1 healthy, 0 lost; a stuck rotor reads 1): wire to the controller's k_ext[2] for allocation 2", k_true[1]),
        output!("k_true[3]", "1", "True thrust effectiveness of rotor 3 (1 healthy, 0 lost; a stuck rotor reads 1): wire to the controller's k_ext[3] for allocation 2", k_true[2]),
        output!("k_true[4]", "1", "True thrust effectiveness of rotor 4 (1 healthy, 0 lost; a stuck rotor reads 1): wire to the controller's k_ext[4] for allocation 2", k_true[3]),
        Variable::<M> {
            name: "crashed",
            description: "The airframe has touched the ground (ground = true); the plant keeps integrating",
            causality: Causality::Output,
            variability: Variability::Discrete,
            value: Value::Boolean {
                get: |m| m.outputs.crashed,
                set: None,
            },
            initial_dependencies: &[],
        },
        real_parameter!("mass", "kg", ranges::MASS, "True total mass m (Table 1 by default)", config.params.mass),
        real_parameter!("arm_length", "m", ranges::ARM_LENGTH, "True distance l from the centre of mass to each rotor axis", config.params.arm_length),
        real_parameter!("rotor_inertia", "kg.m2", ranges::ROTOR_INERTIA, "True moment of inertia J_R of one rotor about its spin axis", config.params.rotor_inertia),
        real_parameter!("inertia_x", "kg.m2", ranges::INERTIA, "True principal moment of inertia I_x about body x", config.params.inertia_x),
        real_parameter!("inertia_y", "kg.m2", ranges::INERTIA, "True principal moment of inertia I_y about body y", config.params.inertia_y),
        real_parameter!("inertia_z", "kg.m2", ranges::INERTIA, "True principal moment of inertia I_z about body z", config.params.inertia_z),
        real_parameter!("thrust_coefficient", "N.s2/rad2", ranges::ROTOR_COEFFICIENT, "True thrust coefficient K_f: rotor thrust = K_f omega^2", config.params.thrust_coefficient),
        real_parameter!("drag_coefficient", "N.m.s2/rad2", ranges::ROTOR_COEFFICIENT, "True drag-torque coefficient K_m: reaction torque = K_m omega^2", config.params.drag_coefficient),
        real_parameter!("omega_max", "rad/s", ranges::OMEGA_MAX, "Maximum rotor speed: commands are limited to [0, omega_max]", config.params.omega_max),
        real_parameter!("gravity", "m/s2", ranges::GRAVITY, "Gravitational acceleration g, along -z of the world frame", config.params.gravity),
        int_parameter!("motor.kind", 0, 1, "Motor model: 0 = ideal (speed = limited command at once, the paper's assumption); 1 = first-order lag with motor.time_constant", motor_kind),
        real_parameter!("motor.time_constant", "s", ranges::TIME_CONSTANT, "Time constant T of the first-order motor, T dw/dt = w_target - w (motor.kind = 1)", motor_time_constant),
        real_parameter!("motor.time_constant_down", "s", ranges::TIME_CONSTANT_DOWN, "Time constant of the first-order motor while the speed falls (motor.kind = 1); 0 = motor.time_constant", motor_time_constant_down),
        real_parameter!("motor.slew_limit", "rad/s2", ranges::SLEW_LIMIT, "Largest rotor acceleration |dw/dt| of the first-order motor (motor.kind = 1); 0 = no limit", motor_slew_limit),
    fault_row!(rotor, 1, 0),
    fault_row!(time, 1, 0),
    fault_row!(kind, 1, 0),
    fault_row!(level, 1, 0),
    fault_row!(rotor, 2, 1),
    fault_row!(time, 2, 1),
    fault_row!(kind, 2, 1),
    fault_row!(level, 2, 1),
    fault_row!(rotor, 3, 2),
    fault_row!(time, 3, 2),
    fault_row!(kind, 3, 2),
    fault_row!(level, 3, 2),
    fault_row!(rotor, 4, 3),
    fault_row!(time, 4, 3),
    fault_row!(kind, 4, 3),
    fault_row!(level, 4, 3),
        real_parameter!("sensor_noise.position", "m", ranges::NOISE_POSITION, "Standard deviation of the Gaussian noise on each measured position component (0 = exact)", config.sensor_noise.position),
        real_parameter!("sensor_noise.velocity", "m/s", ranges::NOISE_VELOCITY, "Standard deviation of the Gaussian noise on each measured velocity component", config.sensor_noise.velocity),
        real_parameter!("sensor_noise.euler", "rad", ranges::NOISE_EULER, "Standard deviation of the Gaussian noise on each measured Euler angle", config.sensor_noise.euler),
        real_parameter!("sensor_noise.body_rates", "rad/s", ranges::NOISE_BODY_RATES, "Standard deviation of the Gaussian noise on each measured body rate", config.sensor_noise.body_rates),
        real_parameter!("sensor_noise.rotor_speeds", "rad/s", ranges::NOISE_ROTOR_SPEEDS, "Standard deviation of the Gaussian noise on each measured rotor speed (readings stay >= 0)", config.sensor_noise.rotor_speeds),
        int_parameter!("seed", 0, i32::MAX, "Seed of the measurement-noise stream (ChaCha8), so a run is reproducible", seed),
        real_parameter!("yaw_damping", "N.m.s/rad", ranges::YAW_DAMPING, "Aerodynamic yaw damping c: torque -c r about body z", config.yaw_damping),
        Variable::<M> {
            name: "ground",
            description: "A ground plane at ground_height exists; touching it sets crashed",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            value: Value::Boolean {
                get: |m| m.params.config.ground,
                set: Some(|m, v| {
                    m.params.config.ground = v;
                    m.parameter_changed();
                }),
            },
            initial_dependencies: &[],
        },
        real_parameter!("ground_height", "m", ranges::POSITION, "Height of the ground plane, world z", config.ground_height),
        int_parameter!("plant", 0, 1, "Integrator: 0 = rapier3d rigid body; 1 = Newton-Euler equations with fixed-step RK4", plant_kind),
        count_parameter!("substeps", 1, quadrotor_plant::config::MAX_SUBSTEPS, "Plant integration steps per communication step", substeps),
        real_parameter!("initial.x", "m", ranges::POSITION, "Initial position x, world frame", initial.position[0]),
        real_parameter!("initial.y", "m", ranges::POSITION, "Initial position y, world frame", initial.position[1]),
        real_parameter!("initial.z", "m", ranges::POSITION, "Initial position z (altitude), world frame (z up)", initial.position[2]),
        real_parameter!("initial.vx", "m/s", ranges::VELOCITY, "Initial velocity x, world frame", initial.velocity[0]),
        real_parameter!("initial.vy", "m/s", ranges::VELOCITY, "Initial velocity y, world frame", initial.velocity[1]),
        real_parameter!("initial.vz", "m/s", ranges::VELOCITY, "Initial velocity z, world frame", initial.velocity[2]),
        real_parameter!("initial.phi", "rad", ranges::ANGLE, "Initial roll angle (ZYX Euler)", initial.euler[0]),
        real_parameter!("initial.theta", "rad", RealRange::open(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2), "Initial pitch angle (ZYX Euler), inside (-pi/2, pi/2)", initial.euler[1]),
        real_parameter!("initial.psi", "rad", ranges::ANGLE, "Initial yaw angle (ZYX Euler)", initial.euler[2]),
        real_parameter!("initial.p", "rad/s", ranges::BODY_RATE, "Initial angular velocity about body x", initial.body_rates[0]),
        real_parameter!("initial.q", "rad/s", ranges::BODY_RATE, "Initial angular velocity about body y", initial.body_rates[1]),
        real_parameter!("initial.r", "rad/s", ranges::BODY_RATE, "Initial angular velocity about body z", initial.body_rates[2]),
        count_parameter!("computation_delay_steps", 0, quadrotor_plant::config::MAX_DELAY_STEPS, "Computation delay in communication steps: the rotor command set for t_i acts from t_(i+d) on; until then the rotors keep their initial speeds (0 = none, the paper's setting)", computation_delay_steps),
];

/// Number of rows of the table.
const TABLE_LEN: usize = 79;

/// Before the first step every output is the initial measurement, which depends on every
/// parameter (state, vehicle through the hover speed, noise, seed) and on no input.
static PARAMETER_NAMES: [&str; variables::dependency_count(&ROWS, false, &[])] =
    variables::dependency_names(&ROWS, false, &[]);

/// The variable table (value reference = index): static data, built at compile time, so a
/// host that loads and unloads the library allocates nothing for it.
pub static VARIABLES: [Variable<M>; TABLE_LEN] =
    variables::with_output_dependencies(ROWS, &PARAMETER_NAMES);

/// Units with their SI base-unit exponents.
pub static UNITS: &[Unit] = &[
    Unit::new("rad/s2", 0, 0, -2, 1),
    Unit::new("m", 0, 1, 0, 0),
    Unit::new("m/s", 0, 1, -1, 0),
    Unit::new("m/s2", 0, 1, -2, 0),
    Unit::new("rad", 0, 0, 0, 1),
    Unit::new("rad/s", 0, 0, -1, 1),
    Unit::new("s", 0, 0, 1, 0),
    Unit::new("kg", 1, 0, 0, 0),
    Unit::new("kg.m2", 1, 2, 0, 0),
    Unit::new("N.s2/rad2", 1, 1, 0, -2),
    Unit::new("N.m.s2/rad2", 1, 2, 0, -2),
    Unit::new("N.m.s/rad", 1, 2, -1, -1),
    Unit::new("1", 0, 0, 0, 0),
];
