"""Conformance and hardening through fmpy: stopTime and tolerance of fmi2SetupExperiment, a
step whose end overflows, crafted serialized states with a correct CRC, FMU states owned by
their instance, and NULL memory callbacks (canNotUseMemoryManagementFunctions="true").

Each refusal must be fmi2Error (never fmi2Fatal) with a log line naming the problem.
"""

from __future__ import annotations

import struct
import zlib
from ctypes import byref, c_char, create_string_buffer

import pytest
from fmpy.fmi2 import fmi2CoSimulation, fmi2FMUstate

import ftsta

H = 1e-3


def messages_with(inst, *needles, status=ftsta.ERROR):
    return [m for m in inst.messages if m.status == status and m.message
            and all(n in m.message for n in needles)]


def test_a_step_past_stop_time_is_refused(new_instance):
    inst = new_instance()
    inst.slave.setupExperiment(startTime=0.0, stopTime=0.002)
    inst.slave.enterInitializationMode()
    inst.set(ftsta.hover_inputs())
    inst.slave.exitInitializationMode()
    inst.step(ftsta.hover_inputs(), 0.0, H)
    inst.step(ftsta.hover_inputs(), H, H)
    status = ftsta.status_of(inst.slave.fmi2DoStep, inst.slave.component, 2 * H, H, 1)
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert messages_with(inst, "0.003", "stopTime = 0.002"), inst.text()


@pytest.mark.parametrize("tolerance", [0.0, -1.0, float("nan"), float("inf")])
def test_a_defined_tolerance_that_is_not_positive_is_refused(new_instance, tolerance):
    inst = new_instance()
    status = ftsta.status_of(inst.slave.fmi2SetupExperiment, inst.slave.component, 1,
                             tolerance, 0.0, 0, 0.0)
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert messages_with(inst, "tolerance"), inst.text()


def test_a_step_whose_end_overflows_is_refused(new_instance):
    inst = new_instance()
    inst.initialize(first_inputs=ftsta.hover_inputs(), start_time=1.5e308)
    before = inst.outputs()
    status = ftsta.status_of(inst.slave.fmi2DoStep, inst.slave.component, 1.5e308, 1e308, 1)
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert messages_with(inst, "overflows"), inst.text()
    assert (inst.outputs() == before).all()


def stepped(new_instance):
    inst = new_instance()
    inst.initialize(first_inputs=ftsta.hover_inputs())
    for i in range(5):
        inst.step(ftsta.hover_inputs(), i * H, H)
    return inst


def deserialize_status(inst, blob: bytes):
    buffer = create_string_buffer(blob, size=len(blob)) if blob else (c_char * 1)()
    out = fmi2FMUstate()
    return ftsta.status_of(inst.slave.fmi2DeSerializeFMUstate, inst.slave.component, buffer,
                           len(blob), byref(out))


def with_payload(blob: bytes, n: int) -> bytes:
    """The blob with its payload cut to n bytes, the length field and the CRC-32 made to match
    (layout: magic 8, version 4, GUID length 2 + GUID, payload length 8, payload, CRC 4)."""
    (guid_len,) = struct.unpack_from("<H", blob, 12)
    at = 14 + guid_len
    body = blob[:at] + struct.pack("<Q", n) + blob[at + 8: at + 8 + n]
    return body + struct.pack("<I", zlib.crc32(body))


@pytest.mark.parametrize("n", [0, 1, 9, 16, 17, 25, 40])
def test_a_crafted_short_payload_with_a_correct_crc_is_refused_not_fatal(new_instance, n):
    inst = stepped(new_instance)
    state = inst.slave.getFMUstate()
    blob = bytes(inst.slave.serializeFMUstate(state))
    inst.slave.freeFMUstate(state)
    status = deserialize_status(inst, with_payload(blob, n))
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert not [m for m in inst.messages if m.status == ftsta.FATAL], inst.text()


def test_a_state_of_another_instance_is_refused(new_instance):
    owner = stepped(new_instance)
    other = stepped(new_instance)
    state = owner.slave.getFMUstate()
    status = ftsta.status_of(other.slave.fmi2SetFMUstate, other.slave.component, state)
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert messages_with(other, "not a live state of this instance"), other.text()
    # Its owner still has it and frees it once; a second free is recognised.
    owner.slave.setFMUstate(state)
    raw = fmi2FMUstate(state.value)
    owner.slave.freeFMUstate(state)
    status = ftsta.status_of(owner.slave.fmi2FreeFMUstate, owner.slave.component, byref(raw))
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert messages_with(owner, "already freed"), owner.text()


def test_null_memory_callbacks_are_accepted(new_instance, md):
    inst = new_instance(instantiate=False)
    inst.callbacks.allocateMemory = type(inst.callbacks.allocateMemory)()
    inst.callbacks.freeMemory = type(inst.callbacks.freeMemory)()
    c = inst.slave.fmi2Instantiate(b"no-memory", fmi2CoSimulation, md.guid.encode(),
                                   b"file:///nowhere/resources", byref(inst.callbacks), 0, 0)
    assert c is not None, inst.text()
    inst.slave.component = c  # freed by the fixture
    inst.initialize(first_inputs=ftsta.hover_inputs())
    inst.step(ftsta.hover_inputs(), 0.0, H)
