"""Open loop: the FMU, driven by fmpy, gives the outputs of the Rust controller library called
directly (the `open_loop` example) on the same input table.

Tolerance: |FMU − library| ≤ 1e-12·max(1, |library|) per output and sample. Both sides run the
same Rust code on bit-identical inputs (the table is written with repr() and sampled by fmpy at
its knots), so they should agree to the last bit; 1e-12 leaves room only for a different
floating-point evaluation order, while any mistake in the FMI layer (a wrong value reference,
an input applied one step late, a state advanced twice, the wrong step size) moves the outputs by
many orders of magnitude more (rotor commands change by ~1e-3 rad/s per step here).
"""

from __future__ import annotations

import numpy as np
import pytest
import fmpy

import ftsta

H = 1e-3
N_STEPS = 1500
TOL = 1e-12


def assert_match(fmu_rows: np.ndarray, ref_rows: np.ndarray, times, what: str):
    assert fmu_rows.shape == ref_rows.shape, (fmu_rows.shape, ref_rows.shape)
    scale = np.maximum(1.0, np.abs(ref_rows))
    err = np.abs(fmu_rows - ref_rows) / scale
    worst = np.unravel_index(np.argmax(err), err.shape)
    print(f"{what}: max |FMU - library| / max(1, |library|) = {err.max():.1e} "
          f"over {err.shape[0]} samples x {err.shape[1]} outputs")
    assert err.max() <= TOL, (
        f"{what}: {ftsta.OUTPUT_NAMES[worst[1]]} at t = {times[worst[0]]}: "
        f"FMU {fmu_rows[worst]!r}, library {ref_rows[worst]!r}"
    )


def assert_exercised(rows: np.ndarray, pinned_rotors_allowed: bool = False):
    """The table must make the outputs move, or the comparison would prove little.

    With `pinned_rotors_allowed` a rotor command may sit at 0 rad/s for the whole run: under the
    discontinuous sign law the yaw request is far beyond what the rotors give, so the allocator
    gives yaw up and the roll and pitch torques are recomputed for the yaw acceleration that is
    achieved, which on this open-loop table (the measured state does not respond) holds one
    rotor at its lower limit throughout. Every other output must still move, and every output,
    the pinned one included, is still compared to the library to the bit."""
    for j, name in enumerate(ftsta.REAL_OUTPUT_NAMES[:12]):
        if pinned_rotors_allowed and name.startswith("omega_cmd") and np.all(rows[:, j] == 0.0):
            continue
        assert np.ptp(rows[:, j]) > 0.0, f"{name} never changes in this run"


def reference(tmp_path, times, table, *args):
    csv = tmp_path / "inputs.csv"
    ftsta.write_csv(csv, times, table)
    header, rows = ftsta.run_reference(csv, *args)
    assert header == ["time"] + ftsta.OUTPUT_NAMES
    np.testing.assert_array_equal(rows[:, 0], times)  # exact: the same doubles read back
    return rows[:, 1:]


# `total_loss.rotor = -1`: the FMU's total-loss mode never engages, so the FMU is the control law
# the library reference runs.
NO_LOSS_MODE = {"total_loss.rotor": -1}


def test_simulate_fmu_with_structured_input_matches_library(tmp_path, fmu_path):
    times = ftsta.time_grid(N_STEPS, H)
    table = ftsta.open_loop_inputs(times)
    signals = ftsta.structured_table(times, table)
    result = fmpy.simulate_fmu(
        str(fmu_path),
        start_time=0.0,
        stop_time=float(times[-1]),
        output_interval=H,
        input=signals,
        output=ftsta.OUTPUT_NAMES,
        # The library reference runs the control law alone: keep the FMU's total-loss mode
        # (entered when an estimated effectiveness falls below 0.1, as these random speed
        # samples make it) out of the comparison.
        start_values=NO_LOSS_MODE,
    )
    assert len(result) == len(times), f"fmpy recorded {len(result)} rows, expected {len(times)}"
    np.testing.assert_array_equal(result["time"], times)  # same arithmetic as time_grid
    fmu_rows = np.column_stack([result[n].astype(float) for n in ftsta.OUTPUT_NAMES])
    ref_rows = reference(tmp_path, times, table)
    assert_exercised(ref_rows)
    assert_match(fmu_rows, ref_rows, times, "simulate_fmu vs library")


def variable_grid(n_steps: int) -> np.ndarray:
    # Steps from 0.5 ms to 2.5 ms in an irregular cycle; canHandleVariableCommunicationStepSize.
    steps = np.resize([1e-3, 2.5e-3, 0.5e-3, 1.7e-3, 1e-3 + 1e-17], n_steps)
    return np.concatenate([[0.0], np.cumsum(steps)])


@pytest.mark.parametrize(
    "start_values,args",
    [({}, []), ({"allocation": 2}, ["--allocation", "2"]),
     ({"allocation": 0, "switching": 0}, ["--allocation", "0", "--switching", "0"])],
    ids=["defaults", "allocation=2", "sign-law"],
)
def test_variable_steps_match_library(tmp_path, new_instance, start_values, args):
    times = variable_grid(800)
    table = ftsta.open_loop_inputs(times)
    inst = new_instance()
    inst.initialize(start_values={**NO_LOSS_MODE, **start_values}, first_inputs=ftsta.row_of(table, 0))
    fmu_rows = inst.run(times, table)
    ref_rows = reference(tmp_path, times, table, *args)
    assert_exercised(ref_rows, pinned_rotors_allowed=start_values.get("switching") == 0)
    assert_match(fmu_rows, ref_rows, times, f"variable steps {start_values}")
    if start_values.get("allocation") == 2:
        # With allocation = 2 the allocator uses k_ext as given (all within [0, 1] here).
        k_est = fmu_rows[:, 12:16]
        k_ext = np.column_stack([table[f"k_ext[{i}]"] for i in range(1, 5)])
        np.testing.assert_array_equal(k_est, k_ext)
    assert not [m for m in inst.messages if m.status >= ftsta.WARNING], inst.text()


def test_estimator_finds_a_speed_fault_with_motors_in_the_loop(new_instance):
    """Behaviour, not a comparison: the body is held at hover (all states and references zero)
    and only the motors close the loop: each rotor spins at √k_true of the previous command
    (rotor 4 has k_true = 0.4, a `speed` fault). Then every raw sample (ω/ω_d)² equals k_true
    exactly, so the estimate of eqs. (30)–(31) must converge to 0.4 for rotor 4 and report the
    healthy rotors as 1. Tolerance 1e-6: the filter's time constant is 0.05 s, so after 1.5 s the
    remaining transient is e^(−30)·0.6 ≈ 6e-14, and 1e-6 still fails any wrong exponent (speed
    ratio instead of its square would give √0.4 ≈ 0.63)."""
    k_true = np.array([1.0, 1.0, 1.0, 0.4])
    times = ftsta.time_grid(1500, H)
    inputs = {name: 0.0 for name in ftsta.INPUT_NAMES}
    inputs.update({f"k_ext[{i}]": 1.0 for i in range(1, 5)})
    inst = new_instance()
    inst.initialize(first_inputs=inputs)
    omega = inst.outputs()[:4] * np.sqrt(k_true)  # rotors answering the initial command
    for i in range(len(times) - 1):
        inputs.update({f"omega_meas[{j + 1}]": omega[j] for j in range(4)})
        out = inst.step(inputs, times[i], H)
        omega = out[:4] * np.sqrt(k_true)
    k_est = out[12:16]
    assert abs(k_est[3] - 0.4) < 1e-6, f"k_est = {k_est}"
    np.testing.assert_array_equal(k_est[:3], 1.0)
