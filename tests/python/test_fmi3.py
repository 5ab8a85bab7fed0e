"""The FMI 3.0 archives (`target/fmu/<id>-fmi3.fmu`): fmpy's FMI 3 validation, the variables
against the FMI 2.0 archive's (names, value references, causalities, variabilities, units and
start values must be the same contract), an FMI 3 simulation by fmpy, and the FMI 3 controller
against the FMI 2 one in lockstep on the paper-fault closed loop: bit for bit, since both
archives carry one library and the two APIs share one model and one state machine."""

from __future__ import annotations

import zipfile

import fmpy
import numpy as np
import pytest
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

import ftsta
from test_cross_tool_paper_fault import controller_inputs, initial_plant, load_scenario

MODELS = ["FtStaController", "QuadrotorPlant", "Reference"]
FMU_DIR = ftsta.DEFAULT_FMU.parent
FMI3_TYPE = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}


def archive(model: str, version: int) -> str:
    path = FMU_DIR / (f"{model}-fmi3.fmu" if version == 3 else f"{model}.fmu")
    if not path.is_file():
        pytest.fail(f"{path} is missing: run `cargo xtask fmu`", pytrace=False)
    return str(path)


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validates_the_fmi3_archive(model):
    path = archive(model, 3)
    problems = validate_fmu(path)
    assert problems == [], "fmpy.validation.validate_fmu:\n" + "\n".join(problems)
    md = fmpy.read_model_description(path)
    assert md.fmiVersion == "3.0"
    assert md.coSimulation is not None and md.modelExchange is None
    assert md.coSimulation.modelIdentifier == model
    with zipfile.ZipFile(path) as z:
        binaries = sorted(n for n in z.namelist() if n.startswith("binaries/"))
        assert binaries == sorted(f"binaries/{folder}/{model}.{ext}"
                                  for folder, (ext, _) in PLATFORMS.items()), binaries
        for folder, (ext, machine) in PLATFORMS.items():
            head = z.read(f"binaries/{folder}/{model}.{ext}")[:4096]
            assert binary_machine(head) == machine, (folder, binary_machine(head))


# FMI 3.0 §2.5.1.1 platform tuples the archives carry: the file extension and the machine the
# binary's header must name (ELF e_machine / PE COFF Machine).
PLATFORMS = {
    "x86_64-linux": ("so", "ELF x86-64"),
    "x86_64-windows": ("dll", "PE x86-64"),
    "aarch64-linux": ("so", "ELF aarch64"),
}


def binary_machine(head: bytes) -> str:
    """The object format and machine a shared library's first bytes declare, read from the
    headers themselves (ELF: e_ident, e_type, e_machine; PE: the DOS stub's e_lfanew, the
    "PE\\0\\0" signature, the COFF Machine and the DLL characteristic), so a binary built for
    the wrong target or copied into the wrong folder is named as what it is."""
    if head[:4] == b"\x7fELF":
        # 64-bit little-endian shared object (ET_DYN = 3).
        if head[4] != 2 or head[5] != 1 or int.from_bytes(head[16:18], "little") != 3:
            return "ELF, not a 64-bit little-endian shared object"
        machine = int.from_bytes(head[18:20], "little")
        return {0x3E: "ELF x86-64", 0xB7: "ELF aarch64"}.get(machine, f"ELF machine {machine:#x}")
    if head[:2] == b"MZ":
        pe = int.from_bytes(head[0x3C:0x40], "little")
        if head[pe:pe + 4] != b"PE\0\0":
            return "MZ without a PE header"
        machine = int.from_bytes(head[pe + 4:pe + 6], "little")
        characteristics = int.from_bytes(head[pe + 22:pe + 24], "little")
        if not characteristics & 0x2000:  # IMAGE_FILE_DLL
            return "PE image that is not a DLL"
        return {0x8664: "PE x86-64", 0xAA64: "PE arm64"}.get(machine, f"PE machine {machine:#x}")
    return "neither ELF nor PE"


def test_the_binary_format_reader_tells_the_platforms_apart():
    # Synthetic headers with only the fields the reader looks at, so the reader itself is
    # checked against the ELF and PE specifications and not only against the archives.
    elf = bytearray(64)
    elf[:6] = b"\x7fELF\x02\x01"
    elf[16:18] = (3).to_bytes(2, "little")
    elf[18:20] = (0xB7).to_bytes(2, "little")
    assert binary_machine(bytes(elf)) == "ELF aarch64"
    elf[18:20] = (0x3E).to_bytes(2, "little")
    assert binary_machine(bytes(elf)) == "ELF x86-64"
    elf[16:18] = (2).to_bytes(2, "little")  # ET_EXEC
    assert binary_machine(bytes(elf)).startswith("ELF, not")
    pe = bytearray(0x200)
    pe[:2] = b"MZ"
    pe[0x3C:0x40] = (0x80).to_bytes(4, "little")
    pe[0x80:0x84] = b"PE\0\0"
    pe[0x84:0x86] = (0x8664).to_bytes(2, "little")
    pe[0x96:0x98] = (0x2022).to_bytes(2, "little")
    assert binary_machine(bytes(pe)) == "PE x86-64"
    pe[0x96:0x98] = (0x0022).to_bytes(2, "little")
    assert binary_machine(bytes(pe)) == "PE image that is not a DLL"
    assert binary_machine(b"\0" * 64) == "neither ELF nor PE"


@pytest.mark.parametrize("model", MODELS)
def test_the_fmi3_variables_are_the_fmi2_contract(model):
    md2 = fmpy.read_model_description(archive(model, 2))
    md3 = fmpy.read_model_description(archive(model, 3))
    assert md3.guid == md2.guid, "instantiationToken is the GUID"

    def unit(v):
        return v.unit if v.unit is not None else (v.declaredType.unit if v.declaredType else None)

    def rows(md, types):
        return sorted((v.name, v.valueReference, v.causality, v.variability, types(v.type),
                       unit(v), v.start, v.min, v.max)
                      for v in md.modelVariables if v.causality != "independent")

    assert rows(md3, str) == rows(md2, FMI3_TYPE.get)
    independent = [v for v in md3.modelVariables if v.causality == "independent"]
    assert [(v.name, v.type, unit(v)) for v in independent] == [("time", "Float64", "s")]
    assert md3.defaultExperiment.stepSize == md2.defaultExperiment.stepSize


def test_fmpy_simulates_the_fmi3_reference_exactly_as_the_fmi2_one():
    # The reference generator has no inputs: fmpy's own master runs it alone, in both versions,
    # with a sine on z.
    start = {"z.kind": 2, "z.amplitude": 0.5, "z.angular_frequency": 3.0, "z.offset": 1.0}
    results = [fmpy.simulate_fmu(archive("Reference", v), stop_time=2.0, output_interval=0.01,
                                 start_values=start) for v in (2, 3)]
    names = [n for n in results[0].dtype.names if n != "time"]
    assert names and set(names) <= set(results[1].dtype.names)
    assert len(results[0]) == len(results[1]) > 100
    for n in names:
        a, b = results[0][n], results[1][n]
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), n
    # Against the formula: the same sin of the same t, so only the rounding of t·ω differs
    # (|t| <= 2, ω = 3: a few 1e-16); 1e-12 is far below a step of lag (1.5e-2 per 0.01 s).
    t, z = results[1]["time"], results[1]["ref.z"]
    assert np.max(np.abs(z - (1.0 + 0.5 * np.sin(3.0 * t)))) < 1e-12


class Instance3:
    """One FMI 3 controller instance (fmpy's FMU3Slave) with its log."""

    def __init__(self, path: str, unzipdir: str, name: str):
        self.md = fmpy.read_model_description(path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.messages: list[tuple[int, str]] = []

        def log(_env, status, category, message):
            self.messages.append((status, (message or b"").decode()))

        self.slave = FMU3Slave(guid=self.md.guid, unzipDirectory=unzipdir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName=name)
        self.slave.instantiate(logMessage=log)
        self.outputs = [self.vars[n].valueReference for n in ftsta.REAL_OUTPUT_NAMES]

    def set(self, values: dict) -> None:
        """Sets by name with the setter of the declared type (the Float64 ones in one call)."""
        by_type = {"Float64": ([], [], float), "Int32": ([], [], int), "Boolean": ([], [], bool)}
        for name, value in values.items():
            vrs, vals, cast = by_type[self.vars[name].type]
            vrs.append(self.vars[name].valueReference)
            vals.append(cast(value))
        for ty, setter in [("Float64", self.slave.setFloat64), ("Int32", self.slave.setInt32),
                           ("Boolean", self.slave.setBoolean)]:
            if by_type[ty][0]:
                setter(by_type[ty][0], by_type[ty][1])

    def initialize(self, start_values: dict, first_inputs: dict) -> None:
        self.slave.enterInitializationMode(startTime=0.0)
        self.set(start_values)
        self.set(first_inputs)
        self.slave.exitInitializationMode()

    def step(self, inputs: dict, t: float, h: float) -> np.ndarray:
        self.set(inputs)
        event, terminate, early, last = self.slave.doStep(currentCommunicationPoint=t,
                                                          communicationStepSize=h)
        assert (event, terminate, early) == (False, False, False) and last == t + h
        reals = self.slave.getFloat64(self.outputs)
        saturated = self.slave.getBoolean([self.vars["saturated"].valueReference])
        return np.array(reals + [1.0 if saturated[0] else 0.0])


def test_paper_fault_fmi3_controller_equals_the_fmi2_one_bit_for_bit(md, unzipdir,
                                                                      tmp_path):
    """Both controllers see the same inputs at every step of the paper-fault closed loop (the
    Python plant driven by the FMI 2 controller's commands); every output of every step must
    have the same bits."""
    scenario = load_scenario()
    h, n = scenario["step"], round(scenario["duration"] / scenario["step"])
    path3 = archive("FtStaController", 3)
    fmu3 = Instance3(path3, fmpy.extract(path3, unzipdir=str(tmp_path / "fmi3")), "fmi3")
    fmu2 = ftsta.Instance(md, unzipdir, name="fmi2")
    quad, faults = initial_plant(md, scenario)

    def inputs_at(t):
        return controller_inputs(quad, scenario["reference"], t)

    params = scenario.get("parameters", {})
    fmu2.initialize(start_values=params, first_inputs=inputs_at(0.0))
    fmu3.initialize(params, inputs_at(0.0))
    next_fault, first_difference, k_est4 = 0, None, None
    try:
        for i in range(n):
            t = i * h
            inputs = inputs_at(t)
            out2 = fmu2.step(inputs, t, h)
            out3 = fmu3.step(inputs, t, h)
            if first_difference is None and not np.array_equal(out2.view(np.uint64),
                                                               out3.view(np.uint64)):
                first_difference = (t, out2, out3)
            while next_fault < len(faults) and faults[next_fault]["time"] <= t + 1e-9:
                quad.speed_fault(faults[next_fault]["rotor"], faults[next_fault]["level"])
                next_fault += 1
            quad.set_commands(out2[0:4])
            quad.step(h)
            k_est4 = out2[ftsta.REAL_OUTPUT_NAMES.index("k_est[4]")]
    finally:
        fmu2.free()
        fmu3.slave.terminate()
        fmu3.slave.freeInstance()
    assert first_difference is None, f"first difference at t = {first_difference[0]} s"
    # The fault was flown (not two copies of a healthy flight).
    assert abs(k_est4 - 0.4) < 0.05
    assert not [m for m in fmu3.messages if m[0] >= 1], fmu3.messages


def test_fmi3_state_round_trip_through_fmpy(tmp_path):
    """fmi3GetFMUState / SerializeFMUState / DeserializeFMUState through fmpy: a run restored
    from a serialized state repeats itself bit for bit."""
    path = archive("Reference", 3)
    md = fmpy.read_model_description(path)
    unzip = fmpy.extract(path, unzipdir=str(tmp_path / "ref"))
    slave = FMU3Slave(guid=md.guid, unzipDirectory=unzip,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="ref")
    slave.instantiate()
    outputs = [v.valueReference for v in md.modelVariables
               if v.causality == "output" and v.type == "Float64"]
    slave.enterInitializationMode(startTime=0.0)
    slave.exitInitializationMode()
    h = 0.01
    for i in range(50):
        slave.doStep(i * h, h)
    state = slave.getFMUState()
    blob = slave.serializeFMUState(state)

    def run():
        for i in range(50, 120):
            slave.doStep(i * h, h)
        return np.array(slave.getFloat64(outputs))

    first = run()
    restored = slave.deserializeFMUState(blob)
    slave.setFMUState(restored)
    again = run()
    assert np.array_equal(first.view(np.uint64), again.view(np.uint64))
    slave.freeFMUState(state)
    slave.freeFMUState(restored)
    slave.terminate()
    slave.freeInstance()
