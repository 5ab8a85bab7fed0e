"""A quadrotor plant in plain Python, written from the physics (not from the Rust plants), for
the cross-tool test in which fmpy is the co-simulation master.

Rigid body with full rotational dynamics: world frame z up; body frame x forward, y left, z up
along the rotor axes; attitude as ZYX Euler angles η = (φ, θ, ψ), R = Rz(ψ)·Ry(θ)·Rx(φ). State
integrated: position p and velocity v (world), η, body rates ω = (p, q, r):

    ṗ = v
    m·v̇ = R(η)·(0, 0, ΣT_i) − m·g·e_z
    η̇ = W(η)·ω                       (ZYX kinematics; fine away from θ = ±90°)
    I·ω̇ = Σ r_i × (0, 0, T_i) + Σ τ_drag,i·e_z − ω × I·ω − ω × (h·e_z)

Rotor i sits at r_i (1 at −x, 2 at −y, 3 at +x, 4 at +y, arm l), T_i = k_aero,i·K_f·ω_i². Rotors 1
and 3 spin counter-clockwise seen from above (angular velocity +z), 2 and 4 clockwise; a
rotor's drag torque on the body opposes its spin: τ_drag,i = −s_i·k_aero,i·K_m·ω_i² with s_i = +1
for counter-clockwise, so rotors 2 and 4 yaw the body positive. The rotors' angular momentum
along body z is h = J_R·Σ s_i·ω_i. Integration: classical RK4 on the 12 states with the rotor
speeds held over the step (zero-order hold, as the controller's commands are).

Motors are ideal (speed = command); a `speed` fault makes rotor i spin at √k·command, so its
thrust effectiveness is k and its measured speed shows it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class Airframe:
    """Physical parameters, SI units."""

    mass: float
    arm_length: float
    rotor_inertia: float
    inertia: tuple[float, float, float]
    thrust_coefficient: float
    drag_coefficient: float
    omega_max: float
    gravity: float


ROTOR_POSITION = [(-1.0, 0.0), (0.0, -1.0), (1.0, 0.0), (0.0, 1.0)]  # × arm length, body x, y
SPIN = [1.0, -1.0, 1.0, -1.0]  # +1: counter-clockwise seen from above


@dataclass
class Quadrotor:
    airframe: Airframe
    position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    velocity: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    euler: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    rates: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    omega: list[float] = field(default_factory=lambda: [0.0] * 4)
    # √(speed factor) per rotor: 1 healthy, √k for a `speed` fault of level k.
    speed_factor: list[float] = field(default_factory=lambda: [1.0] * 4)

    def hover_speed(self) -> float:
        a = self.airframe
        return math.sqrt(a.mass * a.gravity / (4.0 * a.thrust_coefficient))

    def speed_fault(self, rotor: int, level: float) -> None:
        """Rotor `rotor` (1..4) spins at √level of its command from now on."""
        self.speed_factor[rotor - 1] = math.sqrt(level)

    def set_commands(self, omega_cmd) -> None:
        w_max = self.airframe.omega_max
        self.omega = [min(max(self.speed_factor[i] * omega_cmd[i], 0.0), w_max)
                      for i in range(4)]

    def _wrench(self):
        a = self.airframe
        thrust = [a.thrust_coefficient * w * w for w in self.omega]
        tau = [0.0, 0.0, 0.0]
        for i, (x, y) in enumerate(ROTOR_POSITION):
            # r × (0, 0, T) = (r_y·T, −r_x·T, 0)
            tau[0] += a.arm_length * y * thrust[i]
            tau[1] -= a.arm_length * x * thrust[i]
            tau[2] -= SPIN[i] * a.drag_coefficient * self.omega[i] ** 2
        h = a.rotor_inertia * sum(SPIN[i] * self.omega[i] for i in range(4))
        return sum(thrust), tau, h

    def _derivative(self, s, thrust, tau, h):
        a = self.airframe
        _, _, _, vx, vy, vz, ph, th, ps, p, q, r = s
        sph, cph = math.sin(ph), math.cos(ph)
        sth, cth = math.sin(th), math.cos(th)
        sps, cps = math.sin(ps), math.cos(ps)
        f = thrust / a.mass
        ax = (cps * sth * cph + sps * sph) * f
        ay = (sps * sth * cph - cps * sph) * f
        az = cth * cph * f - a.gravity
        dph = p + (sph * q + cph * r) * sth / cth
        dth = cph * q - sph * r
        dps = (sph * q + cph * r) / cth
        ix, iy, iz = a.inertia
        # −ω × (h·e_z) = (−h·q, h·p, 0)
        dp = (tau[0] - (iz - iy) * q * r - h * q) / ix
        dq = (tau[1] - (ix - iz) * r * p + h * p) / iy
        dr = (tau[2] - (iy - ix) * p * q) / iz
        return [vx, vy, vz, ax, ay, az, dph, dth, dps, dp, dq, dr]

    def step(self, dt: float) -> None:
        thrust, tau, h = self._wrench()
        s = self.position + self.velocity + self.euler + self.rates
        k1 = self._derivative(s, thrust, tau, h)
        k2 = self._derivative([x + 0.5 * dt * d for x, d in zip(s, k1)], thrust, tau, h)
        k3 = self._derivative([x + 0.5 * dt * d for x, d in zip(s, k2)], thrust, tau, h)
        k4 = self._derivative([x + dt * d for x, d in zip(s, k3)], thrust, tau, h)
        n = [x + dt / 6.0 * (a + 2.0 * b + 2.0 * c + d)
             for x, a, b, c, d in zip(s, k1, k2, k3, k4)]
        self.position, self.velocity, self.euler, self.rates = n[0:3], n[3:6], n[6:9], n[9:12]
