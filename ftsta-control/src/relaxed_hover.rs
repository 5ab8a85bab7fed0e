//! Flight after the total loss of one rotor: yaw is given up, the vehicle spins about an axis
//! close to its thrust axis, and the three remaining rotors control the direction of that axis,
//! the altitude and the position ("relaxed hover", after Mueller & D'Andrea).
//!
//! Frames: world z up; body frame as in [`crate::geometry`]. Rotor `j` (0-based index) is the
//! lost one; `a` is the unit vector from the centre of mass towards its mount point (body frame,
//! in the rotor plane) and `b = e_z × a`.
//!
//! # Equilibrium
//! A steady spin has constant body rates ω̄ = w_a·a + r·e_z (no component along b) and a constant
//! primary axis n̄ = ω̄/|ω̄|·sign(r) (body frame) that stays vertical in the world. With the two
//! rotors beside the lost one at equal thrust f_s and the opposite rotor at f_o:
//! - vertical force: (2 f_s + f_o)·n̄_z = m·g;
//! - yaw (body z): the drag reactions balance the aerodynamic yaw damping,
//!   `−κ·(spin_s·2 f_s + spin_o·f_o) = γ·r` with κ = K_m/K_f;
//! - about b: the opposite rotor's moment l·f_o balances the gyroscopic terms of Euler's
//!   equations, `l·f_o = w_a·((I_a − I_z)·r − h)` with h = J_R·Σ spin_i ω_i the rotor momentum;
//! - about a: the two side rotors' moments cancel, and Euler's equation has no term there.
//!
//! The tilt α of n̄ from the body z axis is the design choice (w_a = −tan α · r: the axis leans
//! away from the lost rotor); the spin rate r and the thrust split follow from it and from γ by
//! the one-dimensional root search of [`equilibrium`]. With γ = 0 the yaw balance forces
//! f_o = 2 f_s and r is set by the gyroscopic balance alone.

use serde::{Deserialize, Serialize};

use crate::allocation::{Allocation, Allocator};
use crate::geometry::RotorGeometry;
use crate::params::{check_closed, check_open, ParamError, VehicleParams};
use crate::signals::Measurements;

/// A steady spin with one rotor off (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Equilibrium {
    /// Index 0..3 of the lost rotor.
    pub lost_rotor: usize,
    /// Tilt α of the primary axis from body z, rad.
    pub tilt: f64,
    /// Yaw damping γ the balance was computed for, N·m·s.
    pub yaw_damping: f64,
    /// Body rates (p, q, r) of the spin, rad/s.
    pub body_rates: [f64; 3],
    /// Primary axis n̄ (unit, body frame): the direction held vertical.
    pub axis: [f64; 3],
    /// Rotor speeds, rad/s (0 for the lost rotor).
    pub rotor_speeds: [f64; 4],
    /// Total thrust along body z, N.
    pub thrust: f64,
}

/// No steady spin exists for the request, or it needs rotor speeds beyond Ω_max.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    /// A bad argument, naming it.
    #[error("{0}")]
    Param(#[from] ParamError),
    /// The balance has no root in the searched range.
    #[error(
        "no steady spin with rotor {rotor} lost at tilt {tilt} rad and yaw damping {yaw_damping} \
         N·m·s: the gyroscopic balance has no root for |r| up to {max_rate} rad/s"
    )]
    NoSpin {
        /// Rotor number 1..4.
        rotor: usize,
        /// Tilt asked for, rad.
        tilt: f64,
        /// Yaw damping, N·m·s.
        yaw_damping: f64,
        /// Largest spin rate searched, rad/s.
        max_rate: f64,
    },
    /// The spin exists but a rotor would have to exceed Ω_max.
    #[error("the steady spin with rotor {rotor} lost needs rotor speeds {speeds:?} rad/s, beyond omega_max = {omega_max} rad/s")]
    Infeasible {
        /// Rotor number 1..4.
        rotor: usize,
        /// The speeds it would need, rad/s.
        speeds: [f64; 4],
        /// The limit, rad/s.
        omega_max: f64,
    },
}

/// Largest spin rate searched for an equilibrium, rad/s: beyond it the body would be a flywheel,
/// not a vehicle (and rotor speeds, which grow with r², leave any real Ω_max long before).
pub const MAX_SPIN_RATE: f64 = 2000.0;

/// Unit vector towards rotor `j`'s mount point, body frame (x, y), and its principal inertia
/// about that direction. The layout of eq. (6) puts every rotor on a principal axis.
fn arm_direction(params: &VehicleParams, geometry: &RotorGeometry, j: usize) -> ([f64; 2], f64) {
    let [x, y, _] = geometry.rotors[j].position;
    let n = x.hypot(y);
    let a = [x / n, y / n];
    // Inertia about a = a_x²·I_x + a_y²·I_y (principal axes).
    let ia = a[0] * a[0] * params.inertia_x + a[1] * a[1] * params.inertia_y;
    (a, ia)
}

/// The steady spin with rotor `lost_rotor` (index 0..3) off, the primary axis tilted by `tilt`
/// (rad, in [0, 1.2]) from body z, under yaw damping `yaw_damping` (N·m·s, ≥ 0): spin rate in
/// the direction the lost rotor's missing drag reaction gives, thrust split, rotor speeds.
pub fn equilibrium(
    params: &VehicleParams,
    lost_rotor: usize,
    tilt: f64,
    yaw_damping: f64,
) -> Result<Equilibrium, EquilibriumError> {
    params.validate()?;
    if lost_rotor > 3 {
        return Err(ParamError::OutOfRange {
            field: "lost_rotor".into(),
            value: lost_rotor as f64,
            allowed: "{0, 1, 2, 3} (rotor index)".into(),
        }
        .into());
    }
    check_closed("tilt", tilt, 0.0, 1.2)?;
    check_closed("yaw_damping", yaw_damping, 0.0, f64::INFINITY)?;
    let geometry = RotorGeometry::from_params(params);
    let j = lost_rotor;
    let opposite = (j + 2) % 4;
    let sides = [(j + 1) % 4, (j + 3) % 4];
    let spin = |i: usize| geometry.rotors[i].spin.sign();
    let (a, ia) = arm_direction(params, &geometry, j);
    let kf = params.thrust_coefficient;
    let kappa = params.drag_coefficient / kf;
    let l = params.arm_length;
    let iz = params.inertia_z;
    let t = -tilt.tan();
    // Total thrust from the vertical balance.
    let total = params.mass * params.gravity / tilt.cos();
    let spin_side = spin(sides[0]);
    // Yaw balance −κ(spin_s (F − f_o) + spin_o f_o) = γ r, with spin_o = −spin_s:
    // f_o = (F + γ r/(κ spin_s))/2.
    let thrusts = |r: f64| {
        let f_o = 0.5 * (total + yaw_damping * r / (kappa * spin_side));
        (f_o, 0.5 * (total - f_o))
    };
    let speeds = |r: f64| {
        let (f_o, f_s) = thrusts(r);
        let mut w = [0.0; 4];
        w[opposite] = (f_o.max(0.0) / kf).sqrt();
        for &s in &sides {
            w[s] = (f_s.max(0.0) / kf).sqrt();
        }
        w
    };
    // Residual of the balance about b.
    let residual = |r: f64| {
        let (f_o, _) = thrusts(r);
        let w = speeds(r);
        let h = params.rotor_inertia * geometry.net_rotor_speed(&w);
        l * f_o - t * r * ((ia - iz) * r - h)
    };
    // The spin turns the way the missing reaction torque pushes: a clockwise rotor lost leaves
    // net counter-clockwise rotors, whose reaction turns the body clockwise (r < 0).
    let direction = spin(j);
    // Thrusts stay non-negative while |γ r| ≤ κ F.
    let mut max_rate = MAX_SPIN_RATE;
    if yaw_damping > 0.0 {
        max_rate = max_rate.min(kappa * total / yaw_damping);
    }
    const SCAN: usize = 4000;
    let mut prev_r = 0.0;
    let mut prev = residual(0.0);
    let mut root = None;
    for k in 1..=SCAN {
        let r = direction * max_rate * k as f64 / SCAN as f64;
        let v = residual(r);
        if prev == 0.0 || prev * v < 0.0 {
            root = Some((prev_r, r));
            break;
        }
        prev_r = r;
        prev = v;
    }
    let Some((mut lo, mut hi)) = root else {
        return Err(EquilibriumError::NoSpin {
            rotor: j + 1,
            tilt,
            yaw_damping,
            max_rate,
        });
    };
    // Bisection to rounding level: 60 halvings of a bracket below 1 rad/s.
    let f_lo = residual(lo);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if residual(mid) * f_lo > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let r = 0.5 * (lo + hi);
    let w_a = t * r;
    let body_rates = [w_a * a[0], w_a * a[1], r];
    let norm = (1.0 + t * t).sqrt();
    let axis = [t * a[0] / norm, t * a[1] / norm, 1.0 / norm];
    let rotor_speeds = speeds(r);
    if rotor_speeds.iter().any(|&w| w > params.omega_max) {
        return Err(EquilibriumError::Infeasible {
            rotor: j + 1,
            speeds: rotor_speeds,
            omega_max: params.omega_max,
        });
    }
    Ok(Equilibrium {
        lost_rotor: j,
        tilt,
        yaw_damping,
        body_rates,
        axis,
        rotor_speeds,
        thrust: total,
    })
}

/// Settings of the relaxed-hover flight mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RelaxedHoverConfig {
    /// Tilt α of the primary axis from body z at the nominal spin, rad, in [0, 0.6].
    pub tilt: f64,
    /// Yaw damping γ the controller assumes, N·m·s: sets the nominal spin rate r̄ of the tilt
    /// schedule (see [`RelaxedHoverConfig::spin_fraction`]), nothing else.
    pub yaw_damping: f64,
    /// The axis tilt is scheduled on the spin: α·clamp(|r|/(spin_fraction·|r̄|), 0,
    /// max_tilt_factor), and at most α·max(0, G_b/(spin_fraction·Ḡ_b)) with G_b the gyroscopic
    /// coefficient (crate docs, (R6)). Below that spin the vehicle is spinning up and keeps its
    /// axis closer to body z, so the thrust does not throw it sideways before the spin can steer
    /// it.
    pub spin_fraction: f64,
    /// Upper bound of the tilt schedule factor (≥ 1): a faster spin than planned tilts the axis
    /// further, which raises the opposite rotor's share and its reaction torque against the spin.
    pub max_tilt_factor: f64,
    /// Gain of the primary-axis loop, 1/s: the axis error decays at this rate.
    pub axis_gain: f64,
    /// Gain of the roll/pitch-rate loop, 1/s.
    pub rate_gain: f64,
    /// Horizontal position loop stiffness, 1/s².
    pub kp_xy: f64,
    /// Horizontal position loop damping, 1/s.
    pub kd_xy: f64,
    /// Altitude loop stiffness, 1/s².
    pub kp_z: f64,
    /// Altitude loop damping, 1/s.
    pub kd_z: f64,
    /// Altitude loop integral gain, 1/s³.
    pub ki_z: f64,
    /// Largest horizontal acceleration the position loop asks for, m/s².
    pub max_horizontal_accel: f64,
}

impl Default for RelaxedHoverConfig {
    /// Tuned on Table 1 with γ from 0 to 5e-3 N·m·s, ideal and 25 ms motors: the rate loop at
    /// 20/s stays below a 25 ms motor's bandwidth (40 rad/s); the axis loop at 6/s below that;
    /// the position loop (ω_n = 2 rad/s, ζ ≈ 0.9) below the axis loop.
    fn default() -> Self {
        RelaxedHoverConfig {
            tilt: 10f64.to_radians(),
            yaw_damping: 0.0,
            spin_fraction: 0.7,
            max_tilt_factor: 1.5,
            axis_gain: 6.0,
            rate_gain: 20.0,
            kp_xy: 4.0,
            kd_xy: 3.5,
            kp_z: 6.0,
            kd_z: 4.5,
            ki_z: 2.0,
            max_horizontal_accel: 4.0,
        }
    }
}

impl RelaxedHoverConfig {
    /// Refuses out-of-range settings, naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_closed("total_loss.tilt", self.tilt, 0.0, 0.6)?;
        check_closed("total_loss.yaw_damping", self.yaw_damping, 0.0, 1.0)?;
        check_open("total_loss.spin_fraction", self.spin_fraction, 0.0, 1e3)?;
        check_closed("total_loss.max_tilt_factor", self.max_tilt_factor, 1.0, 5.0)?;
        check_open("total_loss.axis_gain", self.axis_gain, 0.0, 1e4)?;
        check_open("total_loss.rate_gain", self.rate_gain, 0.0, 1e4)?;
        check_closed("total_loss.kp_xy", self.kp_xy, 0.0, 1e4)?;
        check_closed("total_loss.kd_xy", self.kd_xy, 0.0, 1e4)?;
        check_closed("total_loss.kp_z", self.kp_z, 0.0, 1e4)?;
        check_closed("total_loss.kd_z", self.kd_z, 0.0, 1e4)?;
        check_closed("total_loss.ki_z", self.ki_z, 0.0, 1e4)?;
        check_open(
            "total_loss.max_horizontal_accel",
            self.max_horizontal_accel,
            0.0,
            1e3,
        )?;
        Ok(())
    }
}

/// Where the relaxed-hover mode flies to: position, velocity and acceleration, world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct HoverTarget {
    /// Position, m.
    pub position: [f64; 3],
    /// Velocity, m/s.
    pub velocity: [f64; 3],
    /// Acceleration, m/s².
    pub accel: [f64; 3],
}

/// Internal state of the relaxed-hover controller.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RelaxedHoverState {
    /// Integral of the altitude error, m·s.
    pub altitude_integral: f64,
    /// Thrust commanded last step, N (for the orbit compensation), 0 before the first step.
    pub last_thrust: f64,
    /// Two-rotor mode: the lagged rotor-speed commands (see
    /// [`RelaxedHoverController::pair_command_lag`]), rad/s.
    #[serde(default)]
    pub pair_command: [f64; 4],
    /// Whether `pair_command` has been initialised from the measured rotor speeds.
    #[serde(default)]
    pub pair_command_started: bool,
}

/// What one relaxed-hover step produces.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RelaxedHoverCommand {
    /// Rotor speed commands, rad/s (0 for the lost rotor).
    pub omega_cmd: [f64; 4],
    /// Thrust and body torques the commands produce, N, N·m.
    pub achieved: [f64; 4],
    /// A rotor limit cut the request.
    pub saturated: bool,
    /// Tilt of the axis target used this step, rad.
    pub scheduled_tilt: f64,
    /// Angle between the primary axis and its target direction, rad.
    pub axis_error: f64,
}

/// Clamp on the body-z component of the target axis used as a divisor: the kinematic inversion
/// is singular when the target direction is perpendicular to the body z axis.
const MIN_AXIS_Z: f64 = 0.3;

/// Body → world rotation of the ZYX Euler angles of eq. (1), row-major.
pub fn rotation_from_euler(euler: [f64; 3]) -> [[f64; 3]; 3] {
    let [phi, theta, psi] = euler;
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    [
        [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
        [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
        [-st, ct * sf, ct * cf],
    ]
}

/// Body → world rotation of the quaternion `[w, x, y, z]`, row-major; `q` is normalised first
/// (a zero quaternion gives the identity).
pub fn rotation_from_quaternion(q: [f64; 4]) -> [[f64; 3]; 3] {
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if n.is_nan() || n <= 0.0 {
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    }
    let [w, x, y, z] = q.map(|v| v / n);
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

fn mul(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

fn mul_t(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| r[0][i] * v[0] + r[1][i] * v[1] + r[2][i] * v[2])
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Relaxed-hover controller for one lost rotor.
///
/// Per step: (1) a PD position loop (PID on altitude) gives the desired acceleration a_d, from
/// which the target direction of the primary axis n_d = (a_d + g·e_z)/|a_d + g·e_z| and the
/// thrust f = m·|a_d + g·e_z|/n̄_z follow; the position and velocity fed back have the orbit
/// removed that the rotating horizontal thrust component drives at the spin rate (it would
/// otherwise be fought at the spin frequency); (2) the target in the body frame, d = Rᵀ·n_d,
/// is driven to n̄ by asking ḋ = −k_n·(d − n̄), which the kinematics ḋ = −ω × d turn into the
/// roll and pitch rates wanted (the spin rate r is measured, not controlled); (3) a rate loop
/// with the rigid-body equations inverted (gyroscopic and rotor-momentum terms included) gives
/// the roll and pitch torques; (4) thrust and the two torques go to the three live rotors, thrust
/// kept first (the allocator of [`crate::allocation`]); the yaw torque is whatever they make.
#[derive(Debug, Clone)]
pub struct RelaxedHoverController {
    params: VehicleParams,
    geometry: RotorGeometry,
    allocator: Allocator,
    config: RelaxedHoverConfig,
    lost_rotor: usize,
    /// Unit vector towards the lost rotor, body (x, y).
    arm: [f64; 2],
    /// Nominal spin rate r̄ (signed) for the configured tilt and assumed yaw damping, rad/s.
    nominal_spin: f64,
    /// Principal inertia about the arm direction a, kg·m².
    inertia_a: f64,
    /// Principal inertia about b = e_z × a, kg·m².
    inertia_b: f64,
    /// Gyroscopic coefficient Ḡ_b = (I_a − I_z)·r̄ − h̄ of the nominal spin (h̄ from its rotor
    /// speeds), N·m·s: the tilt schedule's bound (crate docs, eq. (R6)).
    nominal_gyro: f64,
}

impl RelaxedHoverController {
    /// Controller for rotor `lost_rotor` (index 0..3) lost.
    pub fn new(
        params: &VehicleParams,
        config: &RelaxedHoverConfig,
        lost_rotor: usize,
    ) -> Result<Self, EquilibriumError> {
        config.validate()?;
        let eq = equilibrium(params, lost_rotor, config.tilt, config.yaw_damping)?;
        let geometry = RotorGeometry::from_params(params);
        let (arm, inertia_a) = arm_direction(params, &geometry, lost_rotor);
        // b = e_z × a is a principal axis too (the layout puts a on x or y).
        let inertia_b = arm[1] * arm[1] * params.inertia_x + arm[0] * arm[0] * params.inertia_y;
        let h_nominal = params.rotor_inertia * geometry.net_rotor_speed(&eq.rotor_speeds);
        let nominal_gyro = (inertia_a - params.inertia_z) * eq.body_rates[2] - h_nominal;
        Ok(RelaxedHoverController {
            nominal_gyro,
            inertia_a,
            inertia_b,
            params: *params,
            allocator: Allocator::new(params, &geometry),
            geometry,
            config: *config,
            lost_rotor,
            arm,
            nominal_spin: eq.body_rates[2],
        })
    }

    /// Index 0..3 of the lost rotor.
    pub fn lost_rotor(&self) -> usize {
        self.lost_rotor
    }

    /// The nominal spin rate r̄, rad/s (signed).
    pub fn nominal_spin(&self) -> f64 {
        self.nominal_spin
    }

    /// Whether the spin has reached the rate at which the full tilt is scheduled.
    pub fn spun_up(&self, r: f64) -> bool {
        r * self.nominal_spin.signum() >= self.config.spin_fraction * self.nominal_spin.abs()
    }

    /// Thrust `thrust` (N) and torque `tau_a` (N·m, along a) on the two side rotors alone
    /// (the lost rotor and its opposite off): the side at +b gives +l·f·a, the one at −b −l·f·a,
    /// so f± = (F ± τ_a/l)/2; thrust kept first, τ_a cut to what [0, f_max] leaves.
    fn allocate_pair(&self, thrust: f64, tau_a: f64, k: &[f64; 4]) -> Allocation {
        let p = &self.params;
        let b = [-self.arm[1], self.arm[0]];
        let sides = [(self.lost_rotor + 1) % 4, (self.lost_rotor + 3) % 4];
        let (plus, minus) = {
            let [x, y, _] = self.geometry.rotors[sides[0]].position;
            if x * b[0] + y * b[1] > 0.0 {
                (sides[0], sides[1])
            } else {
                (sides[1], sides[0])
            }
        };
        let kf = p.thrust_coefficient;
        let f_max = |i: usize| kf * k[i] * p.omega_max * p.omega_max;
        let cap = f_max(plus).min(f_max(minus));
        let total = thrust.clamp(0.0, 2.0 * cap);
        let room = (0.5 * total).min(cap - 0.5 * total).max(0.0);
        let half_diff = (0.5 * tau_a / p.arm_length).clamp(-room, room);
        let mut out = Allocation::default();
        for (i, f) in [
            (plus, 0.5 * total + half_diff),
            (minus, 0.5 * total - half_diff),
        ] {
            let per = kf * k[i];
            out.omega_squared[i] = if per > 0.0 { (f / per).max(0.0) } else { 0.0 };
            out.omega[i] = out.omega_squared[i].sqrt().min(p.omega_max);
        }
        let f_plus = kf * k[plus] * out.omega_squared[plus];
        let f_minus = kf * k[minus] * out.omega_squared[minus];
        let tau = p.arm_length * (f_plus - f_minus);
        out.achieved = [f_plus + f_minus, tau * self.arm[0], tau * self.arm[1], 0.0];
        out.thrust_scale = if thrust > 0.0 {
            (total / thrust).min(1.0)
        } else {
            1.0
        };
        out.roll_pitch_scale = if half_diff.abs() < (0.5 * tau_a / p.arm_length).abs() {
            0.0
        } else {
            1.0
        };
        out.saturated = out.thrust_scale < 1.0 || out.roll_pitch_scale < 1.0;
        out.uncontrolled = [false, false, false, true];
        out
    }

    /// Torques along a and b (N·m) that rotor speeds `speeds` make with effectiveness
    /// `k_live` (the lost rotor makes none): τ_a = l·(f₊ − f₋) of the side pair, τ_b = l·f_o.
    fn torque_from_speeds(&self, speeds: &[f64; 4], k_live: &[f64; 4]) -> (f64, f64) {
        let p = &self.params;
        let (a, b) = (self.arm, [-self.arm[1], self.arm[0]]);
        let (mut ta, mut tb) = (0.0, 0.0);
        for (i, rotor) in self.geometry.rotors.iter().enumerate() {
            let k = if i == self.lost_rotor || !k_live[i].is_finite() {
                0.0
            } else {
                k_live[i].clamp(0.0, 1.0)
            };
            let w = if speeds[i].is_finite() {
                speeds[i]
            } else {
                0.0
            };
            let f = k * p.thrust_coefficient * w * w;
            // Moment of a thrust f along body z at (x, y): (y·f, −x·f, 0).
            let [x, y, _] = rotor.position;
            let (mx, my) = (y * f, -x * f);
            ta += a[0] * mx + a[1] * my;
            tb += b[0] * mx + b[1] * my;
        }
        (ta, tb)
    }

    /// Two-rotor mode: the rotor speed commands `omega_cmd` passed through a first-order lag
    /// with time constant max(0, T − τ), T = [`PAIR_COMMAND_LAG`], τ = `motor_time_constant`
    /// (the controller's motor model), so that command lag plus motor lag is at least T;
    /// started from the measured `rotor_speeds`; `dt` = 0 changes nothing.
    pub fn pair_command_lag(
        &self,
        omega_cmd: &[f64; 4],
        rotor_speeds: &[f64; 4],
        motor_time_constant: f64,
        state: &mut RelaxedHoverState,
        dt: f64,
    ) -> [f64; 4] {
        let lag = (PAIR_COMMAND_LAG - motor_time_constant.max(0.0)).max(0.0);
        if lag <= 0.0 {
            return *omega_cmd;
        }
        if !state.pair_command_started {
            state.pair_command_started = true;
            state.pair_command = rotor_speeds.map(|w| if w.is_finite() { w.max(0.0) } else { 0.0 });
        }
        let gain = 1.0 - (-dt / lag).exp();
        let mut out = [0.0; 4];
        for i in 0..4 {
            state.pair_command[i] += gain * (omega_cmd[i] - state.pair_command[i]);
            out[i] = if omega_cmd[i] == 0.0 {
                0.0
            } else {
                state.pair_command[i]
            };
        }
        out
    }

    /// One step: rotor commands from the measurements and the target; `k_live` is the
    /// effectiveness of the rotors (the lost one is taken as 0 whatever it says; 0 on the
    /// opposite rotor too flies on the side pair alone, two opposing rotors lost);
    /// `motor_time_constant` τ (s, ≥ 0; the controller's first-order motor model) sets the
    /// horizon over which the rate loop predicts the body rates (see the crate docs, "Late
    /// entry with motor lag"); advances `state` by `dt`.
    pub fn step_with_motor_lag(
        &self,
        m: &Measurements,
        target: &HoverTarget,
        k_live: &[f64; 4],
        state: &mut RelaxedHoverState,
        dt: f64,
        motor_time_constant: f64,
    ) -> RelaxedHoverCommand {
        let p = &self.params;
        let c = &self.config;
        let g = p.gravity;
        // The rotation itself, not its angles: no ψ wrapping at high spin, no ZYX singularity.
        let rot = match m.quaternion {
            Some(q) => rotation_from_quaternion(q),
            None => rotation_from_euler(m.euler),
        };
        let w = m.body_rates;
        let r = w[2];

        // The opposite rotor lost as well (k = 0 there): two opposing rotors off, see
        // [`crate::two_rotor`]. The same law runs with no torque about b at all: a b-rate the
        // gyroscopic term must brake is steered through ω_a as after a late entry, τ_b is
        // dropped, and the side pair alone carries thrust and τ_a. (Holding the axis on body z
        // and steering the b-rate through ω_a all the time diverged in a replay with a 0.5 m
        // position kick; the tilt schedule and the one-sided override did not.)
        let opposite = (self.lost_rotor + 2) % 4;
        let pair_lost = !(k_live[opposite].is_finite() && k_live[opposite] > 0.0);

        let h = p.rotor_inertia * self.geometry.net_rotor_speed(&m.rotor_speeds);
        let (ia, ib) = (self.inertia_a, self.inertia_b);
        let iz = p.inertia_z;
        let g_b = (ia - iz) * r - h;
        // Tilt schedule on the spin, bounded by the gyroscopic coefficient (crate docs, eqs.
        // (R5)–(R6)): leaning the axis away from the lost rotor needs τ_b = −tan α·r·G_b ≥ 0,
        // so no lean while G_b has not yet taken the sign it has at the nominal spin, and a lean
        // growing with G_b after it (the two-rotor mode keeps the spin schedule alone).
        let mut frac = (r * self.nominal_spin.signum()
            / (c.spin_fraction * self.nominal_spin.abs()))
        .clamp(0.0, c.max_tilt_factor);
        if !pair_lost && self.nominal_gyro.abs() > 1e-12 {
            frac = frac.min((g_b / (c.spin_fraction * self.nominal_gyro)).max(0.0));
        }
        let tilt = c.tilt * frac;
        let t = -tilt.tan();
        let norm = (1.0 + t * t).sqrt();
        let axis = [t * self.arm[0] / norm, t * self.arm[1] / norm, 1.0 / norm];

        // Orbit removal: the thrust component perpendicular to the axis rotates with the body at
        // the world spin rate Ω; its acceleration a_c drives p = −a_c/|Ω|², v = −(Ω × a_c)/|Ω|².
        let axis_world = mul(&rot, axis);
        let ez_world = [rot[0][2], rot[1][2], rot[2][2]];
        let along = dot(ez_world, axis_world);
        let thrust_prev = if state.last_thrust > 0.0 {
            state.last_thrust
        } else {
            p.mass * g
        };
        let a_c = [0, 1, 2].map(|i| thrust_prev / p.mass * (ez_world[i] - along * axis_world[i]));
        let omega_world = mul(&rot, w);
        let w2 = dot(omega_world, omega_world).max(1.0);
        let w_x_ac = cross(omega_world, a_c);
        let pos = [0, 1, 2].map(|i| m.position[i] + a_c[i] / w2);
        let vel = [0, 1, 2].map(|i| m.velocity[i] + w_x_ac[i] / w2);

        // Position and altitude loops.
        let e = [0, 1, 2].map(|i| pos[i] - target.position[i]);
        let ev = [0, 1, 2].map(|i| vel[i] - target.velocity[i]);
        let mut a_d = [
            target.accel[0] - c.kp_xy * e[0] - c.kd_xy * ev[0],
            target.accel[1] - c.kp_xy * e[1] - c.kd_xy * ev[1],
            target.accel[2] - c.kp_z * e[2] - c.kd_z * ev[2] - c.ki_z * state.altitude_integral,
        ];
        let horizontal = a_d[0].hypot(a_d[1]);
        if horizontal > c.max_horizontal_accel {
            let s = c.max_horizontal_accel / horizontal;
            a_d[0] *= s;
            a_d[1] *= s;
        }
        // Never ask for less than a fifth of g upwards: the axis would have to point sideways.
        a_d[2] = a_d[2].max(-0.8 * g);
        let up = [a_d[0], a_d[1], a_d[2] + g];
        let up_norm = dot(up, up).sqrt();
        let n_d = up.map(|x| x / up_norm);
        let thrust = p.mass * up_norm / axis[2];

        // Primary-axis loop: d = Rᵀ n_d → n̄.
        let d = mul_t(&rot, n_d);
        let dd_x = -c.axis_gain * (d[0] - axis[0]);
        let dd_y = -c.axis_gain * (d[1] - axis[1]);
        let dz = d[2].max(MIN_AXIS_Z);
        // ḋ = −ω × d: ḋ_x = −q d_z + r d_y, ḋ_y = −r d_x + p d_z.
        let q_des = (r * d[1] - dd_x) / dz;
        let p_des = (dd_y + r * d[0]) / dz;

        // Rate loop with Euler's equations inverted (rotor momentum from measured speeds),
        // written along a (towards the lost rotor) and b = e_z × a. The live rotors give τ_a of
        // either sign (the two side rotors) but τ_b = l·f_o ≥ 0 only (the opposite rotor):
        // Euler's equation along b, I_b ω̇_b = τ_b − ω_a·G with G = (I_a − I_z)·r − h, can
        // only be driven the other way through the gyroscopic term, by the rate ω_a.
        let (a, b) = (self.arm, [-self.arm[1], self.arm[0]]);
        let w_a = a[0] * w[0] + a[1] * w[1];
        let w_b = b[0] * w[0] + b[1] * w[1];
        let g_a = (iz - ib) * r + h;
        // Motor lag (crate docs, eqs. (R1)–(R3)): the torque the rotors make now, from their
        // measured speeds, keeps acting while the motors follow a new command, so the rates fed
        // back are those one motor time constant ahead, ω̂ = ω + τ·ω̇(measured speeds). With
        // τ = 0 this is ω itself.
        // The two-rotor mode keeps the measured rates and the switching rule below: it has no
        // τ_b at all, and its own command lag (see `pair_command_lag`).
        let tau_m = if pair_lost {
            0.0
        } else {
            motor_time_constant.max(0.0)
        };
        let (w_a, w_b) = if tau_m > 0.0 {
            let (ta, tb) = self.torque_from_speeds(&m.rotor_speeds, k_live);
            (
                w_a + tau_m * (ta - w_b * g_a) / ia,
                w_b + tau_m * (tb - w_a * g_b) / ib,
            )
        } else {
            (w_a, w_b)
        };
        let wa_axis = a[0] * p_des + a[1] * q_des;
        let wb_des = b[0] * p_des + b[1] * q_des;
        let wbdot = c.rate_gain * (wb_des - w_b);
        // The a-rate target is the axis loop's, limited to the half-line of ω_a on which the
        // b-rate loop needs no negative τ_b (eq. (R4)): I_b·ω̇_b,des + ω_a·G ≥ 0. Where the
        // limit cuts, the gyroscopic moment of the limited ω_a brakes the b-rate instead —
        // typically on entry from a state the four-rotor law left rolling towards the lost
        // rotor. The limit moves with the state, not with a switch, so the target has no jumps
        // the motors would have to follow; it is bounded by MAX_RECOVERY_RATE (G passes
        // through zero during spin-up, where the ω_a needed grows without bound).
        let wa_des = if pair_lost {
            // Two rotors lost: the target becomes the braking rate while the b-rate needs
            // braking now (the rule the mode was measured with).
            if ib * wbdot + w_a * g_b < 0.0 && g_b.abs() > 1e-9 {
                (-ib * wbdot / g_b).clamp(-MAX_RECOVERY_RATE, MAX_RECOVERY_RATE)
            } else {
                wa_axis
            }
        } else if g_b.abs() > 1e-9 {
            let needed = -ib * wbdot / g_b;
            if g_b < 0.0 {
                wa_axis.min(needed.max(-MAX_RECOVERY_RATE))
            } else {
                wa_axis.max(needed.min(MAX_RECOVERY_RATE))
            }
        } else {
            wa_axis
        };
        let tau_a = ia * c.rate_gain * (wa_des - w_a) + w_b * g_a;
        // The opposite rotor cannot pull: τ_b below 0 is cut here, so that the allocator does
        // not scale τ_a down with it (its roll/pitch factor is common to both).
        let tau_b = if pair_lost {
            0.0
        } else {
            (ib * wbdot + w_a * g_b).max(0.0)
        };
        let tau_x = tau_a * a[0] + tau_b * b[0];
        let tau_y = tau_a * a[1] + tau_b * b[1];

        let mut k = k_live.map(|x| {
            if x.is_finite() {
                x.clamp(0.0, 1.0)
            } else {
                0.0
            }
        });
        k[self.lost_rotor] = 0.0;
        let alloc = if pair_lost {
            k[opposite] = 0.0;
            self.allocate_pair(thrust, tau_a, &k)
        } else {
            self.allocator.allocate(&[thrust, tau_x, tau_y, 0.0], &k)
        };
        let mut omega_cmd = alloc.omega;
        omega_cmd[self.lost_rotor] = 0.0;
        if pair_lost {
            omega_cmd[opposite] = 0.0;
        }

        // Altitude integral, held while thrust is cut (no wind-up).
        if alloc.thrust_scale >= 1.0 {
            state.altitude_integral = (state.altitude_integral + e[2] * dt)
                .clamp(-ALT_INTEGRAL_LIMIT, ALT_INTEGRAL_LIMIT);
        }
        state.last_thrust = alloc.achieved[0];
        let axis_error = dot(d, axis).clamp(-1.0, 1.0).acos();
        RelaxedHoverCommand {
            omega_cmd,
            achieved: alloc.achieved,
            saturated: alloc.roll_pitch_scale < 1.0 || alloc.thrust_scale < 1.0,
            scheduled_tilt: tilt,
            axis_error,
        }
    }
}

/// Lag the two-rotor mode's rotor speed commands need, s (see
/// [`RelaxedHoverController::pair_command_lag`]).
const PAIR_COMMAND_LAG: f64 = 0.025;

/// Largest a-rate the recovery of the b-rate may ask for, rad/s: near the spin rate where the
/// gyroscopic coefficient G passes through zero the ω_a that would be needed grows without bound.
/// 3 rad/s measured best of 3, 6, 10, 15 on the delayed-detection runs (campaign
/// `total-loss.toml`, k_ext 50–200 ms late) with the earlier switching rule, and of 3, 6, 10
/// with the limit of eq. (R4) (344, 336, 304 of 480 runs meeting every target); larger values
/// tilt the axis further during recovery.
const MAX_RECOVERY_RATE: f64 = 3.0;

/// Bound on the altitude integral, m·s: with k_i = 2/s³ it can supply 1 m/s² (a 10 % mass error).
const ALT_INTEGRAL_LIMIT: f64 = 0.5;
