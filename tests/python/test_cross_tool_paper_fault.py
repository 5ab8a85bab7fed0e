"""Cross-tool closed loop: fmpy as the co-simulation master drives FtStaController.fmu around
a quadrotor written in Python (quadrotor.py: Newton–Euler from the physics, Euler-angle state,
independent of the Rust plants) through the paper-fault scenario, and the run is compared with
the Rust host's `timeseries.csv` for the same scenario on its RK4 plant (`--plant ode`).

Two masters, two plant implementations (different state: Euler angles here, a quaternion
there), one FMU: if the FMU's interface, the host's wiring or either plant's physics were off
(a sign, a frame, a rotor order, a fault model, an input one step late), the runs part at once.
"""

from __future__ import annotations

import csv
import math
import subprocess
import tomllib

import numpy as np
import pytest

import ftsta
from quadrotor import Airframe, Quadrotor

SCENARIO = ftsta.REPO_ROOT / "scenarios" / "paper-fault.toml"

# Compared columns (the host CSV's names) and the state they come from.
STATE_COLUMNS = ["x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r"]


def load_scenario():
    if not SCENARIO.is_file():
        pytest.fail(f"{SCENARIO} is missing", pytrace=False)
    with open(SCENARIO, "rb") as f:
        s = tomllib.load(f)
    # This master implements what paper-fault uses; anything else must not pass silently.
    supported = {"name", "description", "duration", "step", "paper_table", "initial_state",
                 "reference", "parameters", "plant"}
    assert set(s) <= supported, f"scenario keys this test does not model: {set(s) - supported}"
    plant = s.get("plant", {})
    assert set(plant) <= {"ground", "faults"}, f"plant options not modelled: {plant}"
    for fault in plant.get("faults", []):
        assert fault["kind"] == "speed", f"fault kind not modelled: {fault}"
    initial = s.get("initial_state", {})
    assert set(initial) <= {"position"}, f"initial state not modelled: {initial}"
    for channel, ref in s["reference"].items():
        assert ref["kind"] == "sine" and "angular_frequency" in ref, (channel, ref)
    return s


def sine(ref, t):
    """offset + A·sin(ωt + φ0) and its first two derivatives."""
    a, w = ref["amplitude"], ref["angular_frequency"]
    arg = w * t + ref.get("phase", 0.0)
    return (ref.get("offset", 0.0) + a * math.sin(arg), a * w * math.cos(arg),
            -a * w * w * math.sin(arg))


def airframe_from_start_values(md) -> Airframe:
    """The plant's airframe: the FMU's parameter start values (the paper's Table 1), since the
    scenario has no model mismatch."""
    v = {x.name: float(x.start) for x in md.modelVariables
         if x.causality == "parameter" and x.type == "Real"}
    return Airframe(mass=v["mass"], arm_length=v["arm_length"],
                    rotor_inertia=v["rotor_inertia"],
                    inertia=(v["inertia_x"], v["inertia_y"], v["inertia_z"]),
                    thrust_coefficient=v["thrust_coefficient"],
                    drag_coefficient=v["drag_coefficient"], omega_max=v["omega_max"],
                    gravity=v["gravity"])


def initial_plant(md, scenario):
    """The Python plant at the scenario's initial position, at rest in hover, and the
    scenario's rotor faults in time order."""
    quad = Quadrotor(airframe_from_start_values(md))
    quad.position = list(scenario.get("initial_state", {}).get("position", [0.0, 0.0, 0.0]))
    quad.omega = [quad.hover_speed()] * 4
    faults = sorted(scenario.get("plant", {}).get("faults", []), key=lambda f: f["time"])
    return quad, faults


def controller_inputs(quad, refs, t):
    """The controller's inputs at `t`: the plant's state measured exactly, the sine references
    `refs` with their derivatives, and effectiveness 1 (k_ext, which allocation 2 would use)."""
    d = dict(zip(["x", "y", "z"], quad.position))
    d.update(zip(["vx", "vy", "vz"], quad.velocity))
    d.update(zip(["phi", "theta", "psi"], quad.euler))
    d.update(zip(["p", "q", "r"], quad.rates))
    d.update({f"omega_meas[{i + 1}]": quad.omega[i] for i in range(4)})
    for c in ftsta.CHANNELS:
        d[f"ref.{c}"], d[f"ref.{c}_dot"], d[f"ref.{c}_ddot"] = sine(refs[c], t)
    d.update({f"k_ext[{i}]": 1.0 for i in range(1, 5)})
    return d


def python_master(md, unzipdir, scenario):
    """Runs the scenario with fmpy as master; rows like the host's CSV: the state at t_i, the
    command computed from it, and the effectiveness the allocator used."""
    h, duration = scenario["step"], scenario["duration"]
    n = round(duration / h)
    quad, faults = initial_plant(md, scenario)
    inst = ftsta.Instance(md, unzipdir, name="cross-tool")

    def inputs_at(t):
        return controller_inputs(quad, scenario["reference"], t)

    inst.initialize(start_values=scenario.get("parameters", {}), first_inputs=inputs_at(0.0))
    rows = []
    next_fault = 0
    try:
        for i in range(n):
            t = i * h
            out = inst.step(inputs_at(t), t, h)
            rows.append(quad.position + quad.velocity + quad.euler + quad.rates
                        + list(out[0:4]) + list(out[12:16]))
            # Faults due by t (1e-9 s: a schedule time is not missed by clock rounding).
            while next_fault < len(faults) and faults[next_fault]["time"] <= t + 1e-9:
                quad.speed_fault(faults[next_fault]["rotor"], faults[next_fault]["level"])
                next_fault += 1
            quad.set_commands(out[0:4])
            quad.step(h)
    finally:
        inst.free()
    assert not [m for m in inst.messages if m.status >= ftsta.WARNING], inst.text()
    return np.array([i * h for i in range(n)]), np.array(rows)


def rust_host_run(tmp_path):
    """`rapier-plant run scenarios/paper-fault.toml --plant ode`, the Rust host's CSV."""
    out = tmp_path / "host"
    cmd = [*ftsta.workspace_command("rapier-plant"), "run", str(SCENARIO),
           "--plant", "ode", "--out", str(out), "--fmu", str(ftsta.fmu_file())]
    done = subprocess.run(cmd, cwd=ftsta.REPO_ROOT, capture_output=True, text=True,
                          timeout=1500)
    assert done.returncode == 0, f"{' '.join(cmd)} failed:\n{done.stderr[-3000:]}"
    with open(out / "timeseries.csv", newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        data = np.array([[float(c) for c in row] for row in reader])
    return header, data


def test_paper_fault_fmpy_python_plant_matches_rust_host(tmp_path, md, unzipdir):
    scenario = load_scenario()
    times, ours = python_master(md, unzipdir, scenario)
    header, theirs = rust_host_run(tmp_path)
    columns = STATE_COLUMNS + [f"omega_cmd[{i}]" for i in range(1, 5)] + \
        [f"k_est[{i}]" for i in range(1, 5)]
    index = [header.index(c) for c in columns]
    theirs_t = theirs[:, header.index("t")]
    n = min(len(times), len(theirs_t))
    assert n >= len(times) - 1, f"host wrote {len(theirs_t)} rows, this master {len(times)}"
    np.testing.assert_allclose(theirs_t[:n], times[:n], rtol=0, atol=1e-9)
    theirs = theirs[:n, index]
    ours = ours[:n]

    diff = np.abs(ours - theirs)
    worst = {c: float(diff[:, j].max()) for j, c in enumerate(columns)}
    report = ", ".join(f"{c} {worst[c]:.1e}" for c in columns)
    print(f"\ncross-tool paper-fault, max |fmpy+Python plant − Rust host (ode)|: {report}")

    # The rotor-4 fault must be in both runs (not two copies of a healthy flight).
    assert abs(ours[-1, columns.index("k_est[4]")] - 0.4) < 0.05
    # Tolerances. Both plants integrate the same equations with RK4 at 1 ms (local error
    # ~1e-15); what separates them is rounding in two different formulations (Euler angles
    # here, a quaternion there), carried around a stable closed loop for 10 000 steps: measured
    # ≤ 1e-12 rad on the angles, 1e-14 m on z, 1e-11 m on x and y (which drift ~180 m,
    # uncontrolled), ≤ 2e-11 rad/s on the body rates, ≤ 3e-8 rad/s on the rotor commands (the
    # figures move a little with the controller's gains). The bounds sit ~1000× above those and
    # still ~1e5× below what a modelling difference gives: leaving out the rotor gyroscopic
    # torque moves φ by 1e-3 rad, x by 7e-3 m; reversed spin directions move the angles by
    # ~2 rad.
    tolerance = {"x": 1e-7, "y": 1e-7, "z": 1e-9, "phi": 1e-9, "theta": 1e-9, "psi": 1e-9,
                 "vx": 1e-8, "vy": 1e-8, "vz": 1e-9, "p": 1e-8, "q": 1e-8, "r": 1e-8}
    tolerance.update({f"omega_cmd[{i}]": 1e-5 for i in range(1, 5)})
    # k_est: the same estimator fed the same speeds; its activation threshold is a switch, so
    # the bound also shows both runs switched at the same step.
    tolerance.update({f"k_est[{i}]": 1e-9 for i in range(1, 5)})
    failing = {c: worst[c] for c in columns if not worst[c] <= tolerance[c]}
    assert not failing, f"beyond tolerance: {failing}"
