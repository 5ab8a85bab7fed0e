"""FMU state: get/set and serialize/deserialize rewind exactly, fmi2Reset gives back the first
run, instances stay apart, and a serialized state continues in another process.

Every comparison here is exact (tolerance 0): a rewind replays the same deterministic code on
the same inputs from the same state, so any difference at all means some state (integrals,
estimator, last command, time) was not saved or restored.
"""

from __future__ import annotations

import numpy as np
import pytest

import ftsta

H = 1e-3
N = 400
SPLIT = 150  # step at which the state is taken


def grid_and_table(seed_shift: float = 0.0):
    return ftsta.standard_run(N, seed_shift, H)


def started(new_instance, table, **kwargs):
    inst = new_instance(**kwargs)
    inst.initialize(first_inputs=ftsta.row_of(table, 0))
    return inst


def run_steps(inst, times, table, first, last):
    """Outputs after each step first..last-1."""
    return np.array([
        inst.step(ftsta.row_of(table, i), times[i], times[i + 1] - times[i])
        for i in range(first, last)
    ])


def test_get_set_fmu_state_rewinds_exactly(new_instance):
    times, table = grid_and_table()
    inst = started(new_instance, table)
    run_steps(inst, times, table, 0, SPLIT)
    state = inst.slave.getFMUstate()
    first = run_steps(inst, times, table, SPLIT, N)
    inst.slave.setFMUstate(state)
    again = run_steps(inst, times, table, SPLIT, N)
    np.testing.assert_array_equal(again, first)
    # Restoring twice from the same state works too (the state is not consumed).
    inst.slave.setFMUstate(state)
    np.testing.assert_array_equal(run_steps(inst, times, table, SPLIT, N), first)
    inst.slave.freeFMUstate(state)


def test_set_fmu_state_restores_the_outputs_at_once(new_instance):
    times, table = grid_and_table()
    inst = started(new_instance, table)
    run_steps(inst, times, table, 0, SPLIT)
    at_split = inst.outputs()
    state = inst.slave.getFMUstate()
    run_steps(inst, times, table, SPLIT, N)
    inst.slave.setFMUstate(state)
    np.testing.assert_array_equal(inst.outputs(), at_split)
    inst.slave.freeFMUstate(state)


def test_serialize_deserialize_rewinds_exactly(new_instance):
    times, table = grid_and_table()
    inst = started(new_instance, table)
    run_steps(inst, times, table, 0, SPLIT)
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    inst.slave.freeFMUstate(state)
    first = run_steps(inst, times, table, SPLIT, N)
    restored = inst.slave.deSerializeFMUstate(blob)
    inst.slave.setFMUstate(restored)
    inst.slave.freeFMUstate(restored)
    np.testing.assert_array_equal(run_steps(inst, times, table, SPLIT, N), first)


def test_serialized_state_holds_no_pointers(new_instance):
    """The same state serialized by two instances at different addresses gives the same bytes
    (a pointer inside the blob would differ between them)."""
    times, table = grid_and_table()
    blobs = []
    for _ in range(2):
        inst = started(new_instance, table)
        run_steps(inst, times, table, 0, SPLIT)
        state = inst.slave.getFMUstate()
        blobs.append(inst.slave.serializeFMUstate(state))
        inst.slave.freeFMUstate(state)
    assert blobs[0] == blobs[1]


@pytest.mark.parametrize("damage", ["truncated", "flipped byte", "empty"])
def test_corrupted_serialized_state_is_refused(new_instance, damage):
    times, table = grid_and_table()
    inst = started(new_instance, table)
    run_steps(inst, times, table, 0, SPLIT)
    state = inst.slave.getFMUstate()
    blob = bytearray(inst.slave.serializeFMUstate(state))
    inst.slave.freeFMUstate(state)
    if damage == "truncated":
        blob = blob[: len(blob) // 2]
    elif damage == "flipped byte":
        blob[len(blob) // 2] ^= 0x40
    else:
        blob = bytearray()
    from ctypes import byref, c_char, create_string_buffer
    from fmpy.fmi2 import fmi2FMUstate
    buffer = create_string_buffer(bytes(blob), size=len(blob)) if blob else (c_char * 1)()
    out = fmi2FMUstate()
    status = ftsta.status_of(inst.slave.fmi2DeSerializeFMUstate, inst.slave.component, buffer,
                             len(blob), byref(out))
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert any(m.status == ftsta.ERROR for m in inst.messages), inst.text()


def test_run_after_reset_equals_first_run(new_instance):
    times, table = grid_and_table()
    inst = started(new_instance, table)
    first = inst.run(times, table)
    inst.slave.reset()
    inst.initialize(first_inputs=ftsta.row_of(table, 0))
    np.testing.assert_array_equal(inst.run(times, table), first)


def test_reset_restores_start_values(new_instance):
    """A tunable parameter changed before the run is back at its start value after fmi2Reset,
    so the second run equals a run of a fresh instance with defaults."""
    times, table = grid_and_table()
    fresh = started(new_instance, table)
    expected = fresh.run(times, table)
    inst = new_instance()
    inst.initialize(start_values={"allocation": 0, "gains.phi.k": 5.0},
                    first_inputs=ftsta.row_of(table, 0))
    changed = inst.run(times, table)
    assert not np.array_equal(changed, expected)  # the change mattered
    inst.slave.reset()
    inst.initialize(first_inputs=ftsta.row_of(table, 0))
    np.testing.assert_array_equal(inst.run(times, table), expected)


def test_two_instances_with_different_inputs_stay_apart(new_instance):
    times, table_a = grid_and_table()
    _, table_b = grid_and_table(seed_shift=3.0)
    alone_a = started(new_instance, table_a).run(times, table_a)
    alone_b = started(new_instance, table_b).run(times, table_b)
    assert not np.array_equal(alone_a, alone_b)
    a = started(new_instance, table_a, name="a")
    b = started(new_instance, table_b, name="b")
    rows_a, rows_b = [a.outputs()], [b.outputs()]
    for i in range(N):  # interleaved, step by step
        h = times[i + 1] - times[i]
        rows_a.append(a.step(ftsta.row_of(table_a, i), times[i], h))
        rows_b.append(b.step(ftsta.row_of(table_b, i), times[i], h))
    np.testing.assert_array_equal(np.array(rows_a), alone_a)
    np.testing.assert_array_equal(np.array(rows_b), alone_b)


def test_serialized_state_continues_in_another_process(tmp_path, unzipdir):
    """Process A runs to SPLIT, serializes, and runs on to N; process B (a fresh interpreter, a
    fresh load of the library, a fresh instance) deserializes A's blob and runs SPLIT..N: the
    outputs are the same, to the bit."""
    blob = tmp_path / "state.bin"
    a = ftsta.run_worker("state-save", unzipdir, blob, N, SPLIT)
    b = ftsta.run_worker("state-load", unzipdir, blob, N, SPLIT)
    assert len(a["after"]) == N - SPLIT
    np.testing.assert_array_equal(np.array(b["after"]), np.array(a["after"]))
