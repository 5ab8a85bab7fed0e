"""The package and its model description, checked by fmpy's validator and against the variable
contract (docs/fmu-interface.md), whose names are restated in ftsta.py independently of the code that generates
modelDescription.xml."""

from __future__ import annotations

import zipfile

import pytest
from fmpy.validation import validate_fmu

import ftsta


def test_validate_fmu_reports_no_problems(fmu_path):
    problems = validate_fmu(str(fmu_path))
    assert problems == [], "fmpy.validation.validate_fmu:\n" + "\n".join(problems)


def test_package_layout(fmu_path, md):
    with zipfile.ZipFile(fmu_path) as z:
        names = set(z.namelist())
    for required in ["modelDescription.xml", "binaries/linux64/FtStaController.so",
                     "binaries/win64/FtStaController.dll", "documentation/index.html"]:
        assert required in names, f"{required} missing from {fmu_path}: {sorted(names)}"
    with zipfile.ZipFile(fmu_path) as z:
        # An ELF shared object for linux64, a PE image (DOS stub "MZ") for win64; both are run
        # by the C hosts (natively, and under wine).
        assert z.read("binaries/linux64/FtStaController.so")[:4] == b"\x7fELF"
        assert z.read("binaries/win64/FtStaController.dll")[:2] == b"MZ"
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None and md.modelExchange is None
    assert md.coSimulation.modelIdentifier == "FtStaController"
    assert md.variableNamingConvention == "structured"


def test_capability_flags_declared(md):
    # Each flag is exercised for real elsewhere (test_state.py, test_open_loop.py).
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canGetAndSetFMUstate
    assert cs.canSerializeFMUstate


# SI base-unit exponents (kg, m, s, rad) of each unit the contract names.
DIMENSION = {
    "m": (0, 1, 0, 0),
    "m/s": (0, 1, -1, 0),
    "m/s2": (0, 1, -2, 0),
    "rad": (0, 0, 0, 1),
    "rad/s": (0, 0, -1, 1),
    "rad/s2": (0, 0, -2, 1),
    "N": (1, 1, -2, 0),
    "N.m": (1, 2, -2, 0),
    "1": (0, 0, 0, 0),
}


def contract():
    """(name, causality, type, unit) of every variable the contract fixes."""
    rows = []
    for n in ["x", "y", "z"]:
        rows.append((n, "input", "Real", "m"))
    for n in ["vx", "vy", "vz"]:
        rows.append((n, "input", "Real", "m/s"))
    for n in ["phi", "theta", "psi"]:
        rows.append((n, "input", "Real", "rad"))
    for n in ["p", "q", "r"]:
        rows.append((n, "input", "Real", "rad/s"))
    for i in range(1, 5):
        rows.append((f"omega_meas[{i}]", "input", "Real", "rad/s"))
        rows.append((f"k_ext[{i}]", "input", "Real", "1"))
        rows.append((f"omega_cmd[{i}]", "output", "Real", "rad/s"))
        rows.append((f"k_est[{i}]", "output", "Real", "1"))
    for c in ftsta.CHANNELS:
        linear = c == "z"
        rows.append((f"ref.{c}", "input", "Real", "m" if linear else "rad"))
        rows.append((f"ref.{c}_dot", "input", "Real", "m/s" if linear else "rad/s"))
        rows.append((f"ref.{c}_ddot", "input", "Real", "m/s2" if linear else "rad/s2"))
        rows.append((f"s.{c}", "output", "Real", "m/s" if linear else "rad/s"))
    rows.append(("u.thrust", "output", "Real", "N"))
    for c in ["phi", "theta", "psi"]:
        rows.append((f"u.tau_{c}", "output", "Real", "N.m"))
    rows.append(("saturated", "output", "Boolean", None))
    return rows


def dimension_of(md, var):
    unit = var.unit or (var.declaredType.unit if var.declaredType is not None else None)
    if unit is None:
        return None
    units = {u.name: u for u in md.unitDefinitions}
    assert unit in units, f"{var.name}: unit {unit!r} not declared in <UnitDefinitions>"
    b = units[unit].baseUnit
    assert b is not None, f"unit {unit!r} has no <BaseUnit>"
    assert (b.factor, b.offset) == (1.0, 0.0), f"unit {unit!r} is not SI"
    return (b.kg, b.m, b.s, b.rad)


@pytest.mark.parametrize("name,causality,type_,unit", contract(), ids=lambda v: str(v))
def test_contract_variable(md, name, causality, type_, unit):
    variables = {v.name: v for v in md.modelVariables}
    assert name in variables, f"contract variable {name} missing"
    var = variables[name]
    assert var.causality == causality
    assert var.type == type_
    assert var.description, f"{name} has no description"
    if causality == "input":
        assert var.start is not None, f"input {name} has no start value"
    if unit is not None:
        dim = dimension_of(md, var)
        if unit == "1":
            assert dim in (None, DIMENSION["1"]), f"{name} should be dimensionless"
        else:
            assert dim == DIMENSION[unit], f"{name}: dimension {dim}, contract unit {unit}"


# Parameter names and kinds fixed by the project conventions.
PARAMETERS = (
    [(n, "Real", "fixed") for n in ["mass", "arm_length", "rotor_inertia", "inertia_x",
                                     "inertia_y", "inertia_z", "thrust_coefficient",
                                     "drag_coefficient", "omega_max", "gravity",
                                     "boundary_layer"]]
    + [("switching", "Integer", "fixed"), ("allocation", "Integer", "tunable"),
       ("continuous_exponent", "Integer", "fixed")]
    + [(f"gains.{c}.{g}", "Real", "tunable") for c in ftsta.CHANNELS for g in ["lambda", "k"]]
    + [(f"estimator.{n}", "Real", "tunable")
       for n in ["time_constant", "min_command_speed", "activation_threshold"]]
)


@pytest.mark.parametrize("name,type_,variability", PARAMETERS, ids=lambda v: str(v))
def test_parameter(md, name, type_, variability):
    variables = {v.name: v for v in md.modelVariables}
    assert name in variables, f"parameter {name} missing"
    var = variables[name]
    assert (var.causality, var.type, var.variability) == ("parameter", type_, variability)
    assert var.start is not None


PAPER_TABLE_1 = {  # the paper's Table 1 (Parrot AR.Drone 2.0), SI units
    "mass": 0.429, "arm_length": 0.1785, "rotor_inertia": 2.03e-5, "inertia_x": 2.24e-3,
    "inertia_y": 2.98e-3, "inertia_z": 4.80e-3, "thrust_coefficient": 8.05e-6,
    "drag_coefficient": 2.42e-7, "omega_max": 1047.2,
}


def test_model_parameters_start_at_table_1(md):
    variables = {v.name: v for v in md.modelVariables}
    for name, paper in PAPER_TABLE_1.items():
        # Exact: the start value is this decimal written into XML and read back.
        assert float(variables[name].start) == paper, name
    # Default laws: super-twisting and the estimated (fault-aware) allocation.
    assert int(variables["switching"].start) == 2
    assert int(variables["allocation"].start) == 1


def test_outputs_and_initial_unknowns_list_exactly_the_outputs(md):
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    assert {u.variable.name for u in md.outputs} == outputs
    assert set(ftsta.OUTPUT_NAMES) <= outputs


def test_log_categories_declared(md):
    assert len(md.logCategories) > 0
