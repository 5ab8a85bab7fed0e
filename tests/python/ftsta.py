"""Shared helpers of the FMU tests: locating the FMU, instances with a recording logger, the
input table of the open-loop runs and the reference runner (the Rust library called directly).

Variable names come from the contract (docs/fmu-interface.md), restated here; value references are always
looked up in modelDescription.xml, never assumed.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from ctypes import byref, c_void_p
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fmpy import calloc, free
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Real,
    fmi2ValueReference,
)
from fmpy.logging import addLoggerProxy

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_FMU = REPO_ROOT / "target" / "fmu" / "FtStaController.fmu"

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
STATUS_NAMES = ["fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"]

CHANNELS = ["z", "phi", "theta", "psi"]

# The FMU's inputs (contract order), all Real.
INPUT_NAMES = (
    ["x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r"]
    + [f"omega_meas[{i}]" for i in range(1, 5)]
    + [f"ref.{c}" for c in CHANNELS]
    + [f"ref.{c}_dot" for c in CHANNELS]
    + [f"ref.{c}_ddot" for c in CHANNELS]
    + [f"k_ext[{i}]" for i in range(1, 5)]
)

# The FMU's Real outputs (contract order), then the Boolean one.
REAL_OUTPUT_NAMES = (
    [f"omega_cmd[{i}]" for i in range(1, 5)]
    + ["u.thrust", "u.tau_phi", "u.tau_theta", "u.tau_psi"]
    + [f"s.{c}" for c in CHANNELS]
    + [f"k_est[{i}]" for i in range(1, 5)]
)
OUTPUT_NAMES = REAL_OUTPUT_NAMES + ["saturated"]


def fmu_file() -> Path:
    """The FMU under test: $FTSTA_FMU, else target/fmu/FtStaController.fmu."""
    path = Path(os.environ.get("FTSTA_FMU", DEFAULT_FMU))
    if not path.is_file():
        raise FileNotFoundError(
            f"FMU not found at {path}: run `cargo xtask fmu` first (or set FTSTA_FMU)"
        )
    return path


@dataclass
class LogRecord:
    """One message the FMU sent to the logger callback."""

    instance: str | None
    status: int
    category: str | None
    message: str | None

    def __str__(self) -> str:
        return f"[{self.instance}|{STATUS_NAMES[self.status]}|{self.category}] {self.message}"


def _text(raw: bytes | None) -> str | None:
    return None if raw is None else raw.decode("utf-8", errors="replace")


# fmpy formats the FMU's "%s"-style varargs in a native proxy (ctypes cannot receive C varargs),
# and that proxy forwards to one process-wide Python function. So there is one logger for the
# process, and it routes each message to its instance by the componentEnvironment pointer.
_routes: dict[int, list[LogRecord]] = {}
unrouted: list[LogRecord] = []


def _dispatch(env, instance, status, category, message):
    record = LogRecord(_text(instance), status, _text(category), _text(message))
    _routes.get(env or 0, unrouted).append(record)


LOGGER = fmi2CallbackLoggerTYPE(_dispatch)
_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(free)


def make_callbacks(env: int) -> fmi2CallbackFunctions:
    """Callbacks whose logger records into the route of `env`."""
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = LOGGER
    callbacks.allocateMemory = _ALLOCATE
    callbacks.freeMemory = _FREE
    callbacks.componentEnvironment = c_void_p(env)
    addLoggerProxy(byref(callbacks))
    return callbacks


def status_of(function, *args) -> int:
    """Calls an fmpy raw FMI function and returns its status (fmpy raises above fmi2Warning)."""
    try:
        return function(*args)
    except FMICallException as e:
        return e.status


class Instance:
    """One FMU instance (fmpy's FMU2Slave) with its own message list."""

    _next_env = 1

    def __init__(self, md, unzipdir, name: str = "ftsta", logging_on: bool = False,
                 instantiate: bool = True):
        self.md = md
        self.vars = {v.name: v for v in md.modelVariables}
        self.env = Instance._next_env
        Instance._next_env += 1
        self.messages: list[LogRecord] = []
        _routes[self.env] = self.messages
        self.callbacks = make_callbacks(self.env)
        self.slave = FMU2Slave(
            guid=md.guid,
            unzipDirectory=str(unzipdir),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        if instantiate:
            self.slave.instantiate(callbacks=self.callbacks, loggingOn=logging_on)

    # -- variables ------------------------------------------------------------------------------
    def vr(self, name: str) -> int:
        return self.vars[name].valueReference

    def set(self, values: dict) -> None:
        """Sets variables by name with the setter of their declared type (raises on error);
        the Reals go in one fmi2SetReal call, as a master sets its inputs."""
        reals, integers, booleans = ([], []), ([], []), ([], [])
        for name, value in values.items():
            var = self.vars[name]
            if var.type == "Real":
                target, value = reals, float(value)
            elif var.type in ("Integer", "Enumeration"):
                target, value = integers, int(value)
            elif var.type == "Boolean":
                target, value = booleans, bool(value)
            else:
                raise TypeError(f"{name}: type {var.type} not handled")
            target[0].append(var.valueReference)
            target[1].append(value)
        if reals[0]:
            self.slave.setReal(*reals)
        if integers[0]:
            self.slave.setInteger(*integers)
        if booleans[0]:
            self.slave.setBoolean(*booleans)

    def set_real_status(self, vrs, values) -> int:
        """fmi2SetReal on raw value references; returns the status."""
        vr_array = (fmi2ValueReference * len(vrs))(*vrs)
        value_array = (fmi2Real * len(values))(*values)
        return status_of(self.slave.fmi2SetReal, self.slave.component, vr_array, len(vrs),
                         value_array)

    def outputs(self) -> np.ndarray:
        """All outputs in OUTPUT_NAMES order (saturated as 0.0/1.0)."""
        reals = self.slave.getReal([self.vr(n) for n in REAL_OUTPUT_NAMES])
        saturated = self.slave.getBoolean([self.vr("saturated")])
        return np.array(reals + [1.0 if saturated[0] else 0.0])

    # -- life cycle -----------------------------------------------------------------------------
    def initialize(self, start_values: dict | None = None, first_inputs: dict | None = None,
                   start_time: float = 0.0) -> None:
        """setupExperiment, parameters, enter/exit initialization with the first inputs set."""
        self.slave.setupExperiment(startTime=start_time)
        if start_values:
            self.set(start_values)
        self.slave.enterInitializationMode()
        if first_inputs:
            self.set(first_inputs)
        self.slave.exitInitializationMode()

    def step(self, inputs: dict, t: float, h: float) -> np.ndarray:
        """Sets the inputs for time t, fmi2DoStep(t, h), returns the outputs."""
        self.set(inputs)
        self.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        return self.outputs()

    def run(self, times, table: dict, first: int = 0) -> np.ndarray:
        """Rows i = first..len(times)-1 of the sampled-data protocol: row `first` holds the
        outputs as they are now, each next row the outputs of doStep(t_i, t_{i+1} − t_i) with
        the inputs of row i."""
        rows = [self.outputs()]
        for i in range(first, len(times) - 1):
            rows.append(self.step(row_of(table, i), times[i], times[i + 1] - times[i]))
        return np.array(rows)

    def free(self) -> None:
        self.slave.freeInstance()
        _routes.pop(self.env, None)

    def text(self) -> str:
        """All messages, one per line (for assertion messages)."""
        return "\n".join(str(m) for m in self.messages)


def row_of(table: dict, i: int) -> dict:
    return {name: column[i] for name, column in table.items()}


def time_grid(n_steps: int, h: float) -> np.ndarray:
    """t_n = 0 + n·h, computed the way fmpy computes its communication points, so that a table
    on this grid is sampled by fmpy exactly at its knots (no interpolation error)."""
    return 0.0 + np.arange(n_steps + 1) * h


def open_loop_inputs(times, fault_time: float = 0.5) -> dict:
    """A deterministic input table that exercises every input: attitude, rates, position and
    velocity move smoothly; the references and their derivatives are consistent sinusoids; the
    measured rotor speeds wobble about 360 rad/s (near hover for Table 1) and rotor 4 drops to
    √0.4 of that at `fault_time`, a speed fault the estimator must see; k_ext differs from 1."""
    t = np.asarray(times, dtype=float)
    d = {
        "x": 0.1 * np.sin(0.7 * t),
        "y": -0.05 * np.cos(0.4 * t),
        "z": 0.3 * np.sin(0.9 * t),
        "vx": 0.07 * np.cos(0.7 * t),
        "vy": 0.02 * np.sin(0.4 * t),
        "vz": 0.27 * np.cos(0.9 * t),
        "phi": 0.15 * np.sin(1.1 * t),
        "theta": 0.12 * np.sin(0.8 * t + 0.5),
        "psi": 0.4 * np.sin(0.3 * t),
        "p": 0.165 * np.cos(1.1 * t),
        "q": 0.096 * np.cos(0.8 * t + 0.5),
        "r": 0.12 * np.cos(0.3 * t),
    }
    for i in range(1, 5):
        speed = 360.0 + 15.0 * np.sin(3.0 * t + i)
        if i == 4:
            speed = np.where(t >= fault_time, math.sqrt(0.4) * speed, speed)
        d[f"omega_meas[{i}]"] = speed
    amplitude = {"z": 1.0, "phi": 0.3, "theta": -0.25, "psi": 0.5}
    w = 0.5
    for c in CHANNELS:
        a = amplitude[c]
        d[f"ref.{c}"] = a * np.sin(w * t)
        d[f"ref.{c}_dot"] = a * w * np.cos(w * t)
        d[f"ref.{c}_ddot"] = -a * w * w * np.sin(w * t)
    for i, k in enumerate([1.0, 0.9, 1.0, 0.4], start=1):
        d[f"k_ext[{i}]"] = np.full_like(t, k)
    assert set(d) == set(INPUT_NAMES)
    return d


def standard_run(n_steps: int, shift: float = 0.0, h: float = 1e-3):
    """The grid and table of the state tests (shared with worker.py, which must replay exactly
    the same run in another process); `shift` moves the signals in time to get a different
    but equally busy table."""
    times = time_grid(n_steps, h)
    return times, open_loop_inputs(times + shift, fault_time=0.1)


def structured_table(times, table: dict) -> np.ndarray:
    """fmpy's input format: a numpy structured array, first field `time`, then one per input."""
    dtype = [("time", np.float64)] + [(name, np.float64) for name in INPUT_NAMES]
    signals = np.zeros(len(times), dtype=dtype)
    signals["time"] = times
    for name in INPUT_NAMES:
        signals[name] = table[name]
    return signals


def write_csv(path: Path, times, table: dict) -> None:
    """The same table for the reference runner; repr() prints the shortest string that reads
    back as the same double, so both sides see bit-identical inputs."""
    lines = [",".join(["time"] + INPUT_NAMES)]
    for i, t in enumerate(times):
        lines.append(",".join([repr(float(t))] + [repr(float(table[n][i])) for n in INPUT_NAMES]))
    path.write_text("\n".join(lines) + "\n")


def workspace_command(package: str, *, example: str | None = None) -> list[str]:
    """The command that runs a workspace binary: `rapier-plant` (package `rapier-plant`) or an
    example of `package`. When $FTSTA_BIN_DIR is set (`cargo xtask test` sets it to its test
    build's folder), the binary already built there; else `cargo run` in the dev profile, which
    gives the same numbers as --release (Rust does no fast-math at any opt-level, which the 1e-12
    comparisons with the release FMUs check every run)."""
    bin_dir = os.environ.get("FTSTA_BIN_DIR")
    if bin_dir:
        path = Path(bin_dir) / "examples" / example if example else Path(bin_dir) / package
        return [str(path)]
    cargo = os.environ.get("CARGO", "cargo")
    target = ["--example", example] if example else []
    return [cargo, "run", "--quiet", "-p", package, *target, "--"]


def run_reference(csv_path: Path, *args: str) -> tuple[list[str], np.ndarray]:
    """Runs the `open_loop` example (the controller library called directly) on an input CSV;
    returns its header and rows."""
    cmd = [*workspace_command("fmu-controller", example="open_loop"), str(csv_path), *args]
    done = subprocess.run(cmd, cwd=REPO_ROOT, capture_output=True, text=True, timeout=1200)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stderr}")
    lines = done.stdout.strip().splitlines()
    header = lines[0].split(",")
    rows = np.array([[float(c) for c in line.split(",")] for line in lines[1:]])
    return header, rows


def hover_inputs() -> dict:
    """Every input at zero but the effectiveness (1) and the measured rotor speeds (360 rad/s):
    a level vehicle near hover, the inputs the bad-input tests start from."""
    inputs = {name: 0.0 for name in INPUT_NAMES}
    inputs.update({f"k_ext[{i}]": 1.0 for i in range(1, 5)})
    inputs.update({f"omega_meas[{i}]": 360.0 for i in range(1, 5)})
    return inputs


WORKER = Path(__file__).with_name("worker.py")


def run_worker(*args) -> dict:
    """Runs `worker.py ARGS` in a process of its own (a crash there must not take the test
    down) and returns the JSON object of its last output line; the process must exit 0."""
    done = subprocess.run([sys.executable, str(WORKER), *map(str, args)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, (
        f"the process did not survive `{args[0]}` (exit {done.returncode}):\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])
