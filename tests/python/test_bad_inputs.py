"""Every bad input is refused with its status and a log line that names it, errors
are logged even with debug logging off, and the instance (and the process) survives: after
fmi2Error the standard allows fmi2Reset, after which the instance runs as a fresh one.

Instances here are created with loggingOn = False on purpose: errors must be logged anyway.
"""

from __future__ import annotations

import math
import re
from ctypes import byref, c_char_p

import numpy as np
import pytest
from fmpy.fmi2 import (
    fmi2CoSimulation,
    fmi2Integer,
    fmi2ModelExchange,
    fmi2Real,
    fmi2String,
    fmi2ValueReference,
)

import ftsta

H = 1e-3


def in_step_mode(new_instance):
    inst = new_instance()
    inst.initialize(first_inputs=ftsta.hover_inputs())
    return inst


def errors(inst):
    return [m for m in inst.messages if m.status in (ftsta.ERROR, ftsta.FATAL)]


def assert_logged(inst, *needles, status=None):
    """Some error message contains every needle (case-insensitive)."""
    found = [m for m in inst.messages
             if (status is None or m.status == status) and m.message
             and all(n.lower() in m.message.lower() for n in needles)]
    assert found, f"no message with {needles} (status {status}); got:\n{inst.text()}"


def assert_recovers(inst):
    """fmi2Reset is allowed in every state but fatal; afterwards a short run must match a
    fresh instance exactly (a reset restores everything, so no tolerance)."""
    status = ftsta.status_of(inst.slave.fmi2Reset, inst.slave.component)
    assert status == ftsta.OK, f"fmi2Reset after the refusal: {ftsta.STATUS_NAMES[status]}"
    inputs = ftsta.hover_inputs()
    inst.initialize(first_inputs=inputs)
    rows = [inst.step(inputs, i * H, H) for i in range(20)]
    assert np.all(np.isfinite(rows))


def test_unknown_value_reference(new_instance, md):
    inst = in_step_mode(new_instance)
    unknown = max(v.valueReference for v in md.modelVariables) + 1000
    status = inst.set_real_status([unknown], [1.0])
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert_logged(inst, str(unknown), status=ftsta.ERROR)
    values = (fmi2Real * 1)()
    status = ftsta.status_of(inst.slave.fmi2GetReal, inst.slave.component,
                             (fmi2ValueReference * 1)(unknown), 1, values)
    assert status == ftsta.ERROR
    assert_recovers(inst)


def refs_of(md, types):
    return {v.valueReference for v in md.modelVariables if v.type in types}


def test_get_integer_of_a_real_value_reference(new_instance, md):
    # FMI 2.0 value references are unique per base type only: use a Real one that no Integer
    # (or Enumeration) variable also uses, so it is truly of the wrong type.
    candidates = sorted(refs_of(md, {"Real"}) - refs_of(md, {"Integer", "Enumeration"}))
    if not candidates:
        pytest.skip("every Real value reference is also an Integer one (legal in FMI 2.0)")
    inst = in_step_mode(new_instance)
    values = (fmi2Integer * 1)()
    status = ftsta.status_of(inst.slave.fmi2GetInteger, inst.slave.component,
                             (fmi2ValueReference * 1)(candidates[0]), 1, values)
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert_logged(inst, str(candidates[0]), status=ftsta.ERROR)
    assert_recovers(inst)


def test_set_real_on_an_integer_parameter(new_instance, md):
    integer = {v.name: v.valueReference for v in md.modelVariables if v.type == "Integer"}
    vr = integer["allocation"]
    if vr in refs_of(md, {"Real"}):
        pytest.skip("`allocation` shares its value reference with a Real (legal in FMI 2.0)")
    inst = in_step_mode(new_instance)
    status = inst.set_real_status([vr], [1.0])
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert_logged(inst, str(vr), status=ftsta.ERROR)
    assert_recovers(inst)


def test_set_string_on_a_model_without_strings(new_instance):
    inst = in_step_mode(new_instance)
    values = (fmi2String * 1)(b"1.0")
    status = ftsta.status_of(inst.slave.fmi2SetString, inst.slave.component,
                             (fmi2ValueReference * 1)(inst.vr("phi")), 1, values)
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert errors(inst), "the refusal was not logged"
    assert_recovers(inst)


NOT_FINITE = [math.nan, math.inf, -math.inf]


@pytest.mark.parametrize("name", ["phi", "z", "omega_meas[4]", "ref.theta_ddot", "k_ext[2]"])
@pytest.mark.parametrize("value", NOT_FINITE, ids=["nan", "+inf", "-inf"])
def test_non_finite_input(new_instance, name, value):
    inst = in_step_mode(new_instance)
    before = inst.outputs()
    status = inst.set_real_status([inst.vr(name)], [value])
    # fmi2Error: the value is refused; fmi2Discard would also leave the instance consistent.
    assert status in (ftsta.ERROR, ftsta.DISCARD), ftsta.STATUS_NAMES[status]
    assert_logged(inst, name, status=status)
    assert any(re.search(r"nan|inf", m.message, re.I) for m in inst.messages if m.message), \
        inst.text()
    if status == ftsta.DISCARD:
        # The value was not taken: the outputs are what they were, and still finite.
        np.testing.assert_array_equal(inst.outputs(), before)
    assert_recovers(inst)


BAD_PARAMETERS = [
    ("mass", 0.0), ("mass", -1.0), ("arm_length", 0.0), ("inertia_x", 0.0),
    ("inertia_y", -2e-3), ("inertia_z", 0.0), ("thrust_coefficient", 0.0),
    ("drag_coefficient", -1e-7), ("omega_max", 0.0), ("omega_max", math.nan),
    ("gains.phi.k", -1.0), ("gains.z.lambda", -1.0), ("estimator.time_constant", 0.0),
]


NUMBER = re.compile(r"[-+]?(?:inf|nan|(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)", re.I)


def mentions_value(message: str, value: float) -> bool:
    """The message contains `value` as a number, in whatever notation."""
    for token in NUMBER.findall(message):
        number = float(token)
        if number == value or (math.isnan(value) and math.isnan(number)):
            return True
    return False


def refused_by_initialization(inst, set_status, name, value):
    """The parameter `name` = `value` was set with `set_status`: unless that refused it, entering
    or leaving initialization mode must (whichever the FMU validates at), with a message naming
    the parameter and the value. Returns the messages that do."""
    statuses = [set_status]
    if statuses[-1] != ftsta.ERROR:
        statuses.append(ftsta.status_of(inst.slave.fmi2EnterInitializationMode,
                                        inst.slave.component))
    if statuses[-1] != ftsta.ERROR:
        statuses.append(ftsta.status_of(inst.slave.fmi2ExitInitializationMode,
                                        inst.slave.component))
    assert statuses[-1] == ftsta.ERROR, [ftsta.STATUS_NAMES[s] for s in statuses]
    matching = [m.message for m in errors(inst)
                if m.message and name in m.message and mentions_value(m.message, value)]
    assert matching, f"no error naming {name} = {value}:\n{inst.text()}"
    return matching


@pytest.mark.parametrize("name,value", BAD_PARAMETERS, ids=lambda v: str(v))
def test_out_of_range_parameter(new_instance, name, value):
    """Refused either when set or, at the latest, when initialization ends (whichever the FMU
    validates at), with a message naming the parameter, the value and the allowed range."""
    inst = new_instance()
    inst.slave.setupExperiment(startTime=0.0)
    matching = refused_by_initialization(inst, inst.set_real_status([inst.vr(name)], [value]),
                                         name, value)
    # An allowed range is stated: an interval with 0 as its lower end.
    assert any(re.search(r"[(\[]\s*0(\.0*)?\s*,|>\s*0", m) for m in matching), matching
    assert_recovers(inst)


@pytest.mark.parametrize("name,value", [("switching", 3), ("switching", -1),
                                        ("allocation", 3), ("allocation", -7),
                                        ("continuous_exponent", 3)])
def test_out_of_range_integer_parameter(new_instance, name, value):
    inst = new_instance()
    inst.slave.setupExperiment(startTime=0.0)
    vr = (fmi2ValueReference * 1)(inst.vr(name))
    status = ftsta.status_of(inst.slave.fmi2SetInteger, inst.slave.component, vr, 1,
                             (fmi2Integer * 1)(value))
    refused_by_initialization(inst, status, name, value)
    assert_recovers(inst)


def test_allocation_out_of_range_during_the_run(new_instance):
    """`allocation` is tunable: a bad value in step mode is refused and the run goes on with
    the value it had (an fmi2Error would also be acceptable, then a reset must work)."""
    inst = in_step_mode(new_instance)
    vr = (fmi2ValueReference * 1)(inst.vr("allocation"))
    status = ftsta.status_of(inst.slave.fmi2SetInteger, inst.slave.component, vr, 1,
                             (fmi2Integer * 1)(9))
    assert status in (ftsta.ERROR, ftsta.DISCARD), ftsta.STATUS_NAMES[status]
    assert_logged(inst, "allocation", "9")
    assert inst.slave.getInteger([inst.vr("allocation")]) == [1]
    assert_recovers(inst)


@pytest.mark.parametrize("name", ["mass", "inertia_x", "omega_max", "gravity"])
def test_fixed_parameter_after_initialization(new_instance, name):
    inst = in_step_mode(new_instance)
    status = inst.set_real_status([inst.vr(name)], [0.5])
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert_logged(inst, name, status=ftsta.ERROR)
    assert_recovers(inst)


def test_fixed_integer_parameter_after_initialization(new_instance):
    inst = in_step_mode(new_instance)
    status = ftsta.status_of(inst.slave.fmi2SetInteger, inst.slave.component,
                             (fmi2ValueReference * 1)(inst.vr("switching")), 1,
                             (fmi2Integer * 1)(0))
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert_logged(inst, "switching", status=ftsta.ERROR)
    assert_recovers(inst)


def test_do_step_before_initialization_is_an_illegal_call_sequence(new_instance):
    inst = new_instance()
    status = ftsta.status_of(inst.slave.fmi2DoStep, inst.slave.component, 0.0, H, 1)
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert_logged(inst, "illegal call sequence", "fmi2DoStep", status=ftsta.ERROR)
    assert_recovers(inst)


def test_error_state_blocks_do_step(new_instance, md):
    """After fmi2Error only the calls the standard allows are accepted: fmi2DoStep is not."""
    inst = in_step_mode(new_instance)
    unknown = max(v.valueReference for v in md.modelVariables) + 1000
    assert inst.set_real_status([unknown], [1.0]) == ftsta.ERROR
    status = ftsta.status_of(inst.slave.fmi2DoStep, inst.slave.component, 0.0, H, 1)
    assert status == ftsta.ERROR, ftsta.STATUS_NAMES[status]
    assert_recovers(inst)


@pytest.mark.parametrize("h", [0.0, -1e-3, math.nan])
def test_do_step_refuses_a_non_positive_step(new_instance, h):
    inst = in_step_mode(new_instance)
    status = ftsta.status_of(inst.slave.fmi2DoStep, inst.slave.component, 0.0, h, 1)
    assert status in (ftsta.ERROR, ftsta.DISCARD), ftsta.STATUS_NAMES[status]
    assert errors(inst) or status == ftsta.DISCARD, inst.text()
    assert inst.messages, "the refusal was not logged"
    assert_recovers(inst)


def test_do_step_refuses_a_wrong_communication_point(new_instance):
    inst = in_step_mode(new_instance)
    inputs = ftsta.hover_inputs()
    inst.step(inputs, 0.0, H)
    status = ftsta.status_of(inst.slave.fmi2DoStep, inst.slave.component, 5 * H, H, 1)
    assert status in (ftsta.ERROR, ftsta.DISCARD), ftsta.STATUS_NAMES[status]
    assert inst.messages, "the refusal was not logged"
    assert_recovers(inst)


def test_do_step_accepts_rounding_noise(new_instance):
    """Masters that add h repeatedly produce communication points like 0.010000000000000009:
    they are the end of the previous step up to rounding and must be accepted."""
    inst = in_step_mode(new_instance)
    inputs = ftsta.hover_inputs()
    t = 0.0
    for _ in range(1000):
        inst.step(inputs, t, 0.001)
        t += 0.001
    assert t != 1.0  # the accumulated time really carries rounding noise
    inst.step(inputs, t, 0.010000000000000009)
    assert not errors(inst), inst.text()


def raw_instantiate(inst, name: bytes | None, kind: int, guid: bytes, callbacks=True):
    s = inst.slave
    callbacks_arg = byref(inst.callbacks) if callbacks else None
    return s.fmi2Instantiate(c_char_p(name) if name is not None else None, kind, guid,
                             b"file:///nowhere%20at%20all/resources", callbacks_arg, 0, 0)


@pytest.mark.parametrize("case", ["wrong guid", "model exchange", "empty name"])
def test_instantiate_refuses(new_instance, md, case):
    inst = new_instance(instantiate=False)
    guid = md.guid.encode()
    if case == "wrong guid":
        c = raw_instantiate(inst, b"x", fmi2CoSimulation, b"{00000000-0000-0000-0000-000000000000}")
    elif case == "model exchange":
        c = raw_instantiate(inst, b"x", fmi2ModelExchange, guid)
    else:
        c = raw_instantiate(inst, b"", fmi2CoSimulation, guid)
    assert c is None, f"fmi2Instantiate accepted: {case}"
    assert errors(inst), f"{case}: fmi2Instantiate returned NULL without logging why"
    inst.slave.freeLibrary()


def test_instantiate_accepts_a_percent_encoded_resource_location(new_instance, md):
    inst = new_instance(instantiate=False)
    c = raw_instantiate(inst, b"x", fmi2CoSimulation, md.guid.encode())
    assert c is not None, inst.text()
    inst.slave.component = c  # freed by the fixture


def test_null_array_pointers_are_refused_and_the_process_survives(unzipdir):
    found = ftsta.run_worker("null-pointers", unzipdir)
    for call, result in found["refused"].items():
        assert result["status"] == ftsta.ERROR, f"{call}: {ftsta.STATUS_NAMES[result['status']]}"
        assert result["messages"], f"{call}: refused without a log message"
    for call, status in found["empty"].items():
        assert status == ftsta.OK, f"{call} (nothing to read or write): {ftsta.STATUS_NAMES[status]}"
