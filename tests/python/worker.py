"""Runs one FMU scenario in a process of its own and prints its findings as one JSON line.

Used by the tests for what must happen in another process (a state restored in a fresh
process) and for calls that could take the process down if the FMU mishandled them (NULL
pointers, a `%` in a logged text): the parent then checks both the findings and that this
process exited normally.

    python worker.py state-save UNZIPDIR BLOB N SPLIT
    python worker.py state-load UNZIPDIR BLOB N SPLIT
    python worker.py null-pointers UNZIPDIR
    python worker.py percent-log UNZIPDIR NAME CATEGORY
"""

from __future__ import annotations

import json
import sys
from ctypes import POINTER, c_size_t

import fmpy
from fmpy.fmi2 import (
    fmi2Boolean,
    fmi2FMUstate,
    fmi2Integer,
    fmi2Real,
    fmi2String,
    fmi2ValueReference,
)

import ftsta


def started(unzipdir, **kwargs):
    md = fmpy.read_model_description(unzipdir)
    return ftsta.Instance(md, unzipdir, **kwargs)


def state_save(unzipdir, blob_path, n, split):
    n, split = int(n), int(split)
    times, table = ftsta.standard_run(n)
    inst = started(unzipdir)
    inst.initialize(first_inputs=ftsta.row_of(table, 0))
    for i in range(split):
        inst.step(ftsta.row_of(table, i), times[i], times[i + 1] - times[i])
    state = inst.slave.getFMUstate()
    with open(blob_path, "wb") as f:
        f.write(inst.slave.serializeFMUstate(state))
    inst.slave.freeFMUstate(state)
    after = [inst.step(ftsta.row_of(table, i), times[i], times[i + 1] - times[i]).tolist()
             for i in range(split, n)]
    inst.free()
    return {"after": after}


def state_load(unzipdir, blob_path, n, split):
    n, split = int(n), int(split)
    times, table = ftsta.standard_run(n)
    inst = started(unzipdir)
    # A fresh instance brought to step mode with unrelated inputs: the blob must carry all.
    inst.initialize(first_inputs={name: 0.0 for name in ftsta.INPUT_NAMES})
    with open(blob_path, "rb") as f:
        state = inst.slave.deSerializeFMUstate(f.read())
    inst.slave.setFMUstate(state)
    inst.slave.freeFMUstate(state)
    after = [inst.step(ftsta.row_of(table, i), times[i], times[i + 1] - times[i]).tolist()
             for i in range(split, n)]
    inst.free()
    return {"after": after}


def null_pointers(unzipdir):
    """Each get/set with a NULL array and nvr = 1 must be refused (and logged); with nvr = 0 a
    NULL array is legal (nothing to read)."""
    inst = started(unzipdir)
    inst.initialize()
    s, c = inst.slave, inst.slave.component
    vr = (fmi2ValueReference * 1)(inst.vr("phi"))
    null_vr = POINTER(fmi2ValueReference)()
    calls = {
        "fmi2SetReal(vr=NULL)": lambda: s.fmi2SetReal(c, null_vr, 1, (fmi2Real * 1)(0.0)),
        "fmi2SetReal(value=NULL)": lambda: s.fmi2SetReal(c, vr, 1, POINTER(fmi2Real)()),
        "fmi2GetReal(value=NULL)": lambda: s.fmi2GetReal(c, vr, 1, POINTER(fmi2Real)()),
        "fmi2GetReal(vr=NULL)": lambda: s.fmi2GetReal(c, null_vr, 1, (fmi2Real * 1)()),
        "fmi2GetInteger(value=NULL)": lambda: s.fmi2GetInteger(
            c, (fmi2ValueReference * 1)(inst.vr("allocation")), 1, POINTER(fmi2Integer)()),
        "fmi2SetInteger(value=NULL)": lambda: s.fmi2SetInteger(
            c, (fmi2ValueReference * 1)(inst.vr("allocation")), 1, POINTER(fmi2Integer)()),
        "fmi2GetBoolean(value=NULL)": lambda: s.fmi2GetBoolean(
            c, (fmi2ValueReference * 1)(inst.vr("saturated")), 1, POINTER(fmi2Boolean)()),
        "fmi2GetString(value=NULL)": lambda: s.fmi2GetString(
            c, (fmi2ValueReference * 1)(inst.vr("phi")), 1, POINTER(fmi2String)()),
        "fmi2GetFMUstate(state=NULL)": lambda: s.fmi2GetFMUstate(c, POINTER(fmi2FMUstate)()),
        "fmi2SerializedFMUstateSize(size=NULL)": lambda: s.fmi2SerializedFMUstateSize(
            c, fmi2FMUstate(), POINTER(c_size_t)()),
    }
    found = {}
    for name, call in calls.items():
        del inst.messages[:]
        status = ftsta.status_of(call)
        found[name] = {"status": status, "messages": [m.message for m in inst.messages]}
        # Bring the instance back to step mode for the next probe (errors may block it).
        inst.slave.reset()
        inst.initialize()
    del inst.messages[:]
    empty = {
        "fmi2SetReal(nvr=0, NULL)": ftsta.status_of(
            s.fmi2SetReal, c, null_vr, 0, POINTER(fmi2Real)()),
        "fmi2GetReal(nvr=0, NULL)": ftsta.status_of(
            s.fmi2GetReal, c, null_vr, 0, POINTER(fmi2Real)()),
    }
    inst.free()
    return {"refused": found, "empty": empty}


def percent_log(unzipdir, name, category):
    """An instance name and a log category with printf directives in them: every message must
    arrive with them as literal text."""
    inst = started(unzipdir, name=name, logging_on=True)
    categories = (fmi2String * 1)(category.encode("utf-8"))
    status = ftsta.status_of(inst.slave.fmi2SetDebugLogging, inst.slave.component, 1, 1,
                             categories)
    records = [vars(m) for m in inst.messages]
    inst.free()
    return {"status": status, "records": records}


COMMANDS = {
    "state-save": state_save,
    "state-load": state_load,
    "null-pointers": null_pointers,
    "percent-log": percent_log,
}

if __name__ == "__main__":
    command, *args = sys.argv[1:]
    print(json.dumps(COMMANDS[command](*args)))
