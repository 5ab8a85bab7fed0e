"""The paper's SSPs (target/ssp/PaperFault.ssp, PaperNominal.ssp) run as written in every SSP
tool at hand, each holding the paper's tracking on every channel, and the tools agreeing:

- libcosim (PyPI `libcosimpy`, `CosimExecution.from_ssp_file` on the unpacked archive): it
  applies the parameter sets bound to each component (ssd:ParameterBindings on the Component,
  names relative to it) and nothing else, so this is the check that the archive carries them;
- fmpy (`simulate_ssp`), which applies no binding by itself: it is given the system-level set
  the archive keeps for it (names `component.variable`), as fmpy's documentation shows;
- the Rust host (`rapier-plant ssp`, Gauss–Seidel master), which reads both.

Each run's peak tracking error per channel (max |reference − measured| over the 10 s as % of
the reference's half range) is within the paper's table for the scenario (Table 3 for the fault
run, Table 2 for the nominal one; the paper's figures are overshoot, a different measure used
here as a bound, in the constant labelled as the paper's), and within 0.1 percentage point of
the Rust host's run with the master that sequences the step as the tool does:

- fmpy is a Jacobi master whose connectors start at 0: the Rust host's `--master jacobi` is
  the same algorithm (in fact equal to rounding);
- libcosim's fixed-step master exchanges values in initialization mode (one round per
  component), once more after it, and then steps as a Jacobi master: the Rust host's
  `--master initialized-jacobi` (measured: the outputs equal libcosim's to 1e-11 over the first
  50 steps of PaperFault, the references' time a few ulp apart).

The three tools' peaks also lie within 0.1 pp of each other on every channel (fmpy, libcosim,
and the Rust host with libcosim's algorithm). The Gauss–Seidel master has one step of lag less,
which moves the peaks of PaperFault (they lie in the first 30 ms, the fault acting from t = 0)
by up to 0.23 pp on roll against libcosim; those figures are printed, not bounded. A parameter set not applied
(every FMU at its defaults: the references stay at 0) moves the peaks by tens of points.
"""

from __future__ import annotations

import csv
import functools
import subprocess
import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pytest

import ftsta
from test_ssp import CHANNELS, archive, parameter_set, peak_errors_pct

STOP_TIME = 10.0
STEP = 1e-3

# The paper's overshoot in %, per channel z, phi, theta, psi: Table 2 (nominal) and Table 3
# (fault). Bounds for the peak error, not values this code produces.
PAPER_TABLE = {
    "PaperNominal.ssp": ("Table 2", {"z": 2.2, "phi": 0.503, "theta": 0.503, "psi": 0.505}),
    "PaperFault.ssp": ("Table 3", {"z": 4.80, "phi": 5.70, "theta": 5.72, "psi": 15.2}),
}
ARCHIVES = list(PAPER_TABLE)
# Largest difference of a channel's peak error to the Rust host's, percentage points, per tool
# and the Rust master it is compared with (see the module documentation).
AGREEMENT_PP = {"fmpy": ("jacobi", 0.1), "libcosim": ("initialized-jacobi", 0.1)}
# Largest spread of a channel's peak error across the tools (fmpy, libcosim, the Rust host),
# percentage points: the agreement a user moving the archive between tools is promised.
TOOLS_AGREE_PP = 0.1


@functools.lru_cache(maxsize=None)
def rust_peaks(name: str, master: str) -> dict[str, float]:
    """Peak errors of `rapier-plant ssp ARCHIVE --master MASTER` (run once per archive and
    master)."""
    path = archive(name)
    out = Path(ftsta.REPO_ROOT) / "target" / "pytest-ssp-tools" / f"{Path(name).stem}-{master}.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = [*ftsta.workspace_command("rapier-plant"), "ssp", str(path), "--master",
           master, "--stop-time", str(STOP_TIME), "--step", str(STEP), "--out", str(out)]
    done = subprocess.run(cmd, cwd=ftsta.REPO_ROOT, capture_output=True, text=True, timeout=1200)
    assert done.returncode == 0, done.stderr
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    return peak_errors_pct({h: data[:, i] for i, h in enumerate(header)})


def check_against_paper_and_rust(tool: str, name: str, peaks: dict[str, float]):
    table, bounds = PAPER_TABLE[name]
    master, agreement = AGREEMENT_PP[tool]
    rust = rust_peaks(name, master)
    gs = rust_peaks(name, "gauss-seidel")
    for c in CHANNELS:
        print(f"{name} {c:>5}: {tool} {peaks[c]:.4f} %, Rust {master} {rust[c]:.4f} %, "
              f"Rust gauss-seidel {gs[c]:.4f} %, paper's {table} overshoot {bounds[c]} %")
    for c in CHANNELS:
        assert peaks[c] <= bounds[c], (tool, name, c, peaks[c], f"paper's {table}", bounds[c])
        assert abs(peaks[c] - rust[c]) <= agreement, (tool, name, c, peaks[c], master, rust[c])


def libcosim_run(unpacked: Path) -> dict[str, np.ndarray]:
    """The unpacked SSP in libcosim as written (its fixed-step master at 1 ms, to 10 s): the
    plant's attitude and altitude and the reference's signals after every step."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy._internal import get_last_error_message
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    # libcosim prints what the FMUs log at trace level: every FMI call of every step (a quarter
    # of a million lines per run). Warnings and errors still show.
    log_output_level(CosimLogLevel.WARNING)
    nanoseconds = int(round(STEP * 1e9))
    try:
        execution = CosimExecution.from_ssp_file(str(unpacked), step_size=nanoseconds)
    except AssertionError:
        pytest.fail(f"libcosim cannot load {unpacked}: {get_last_error_message()}", pytrace=False)
    observer = CosimObserver.create_last_value()
    assert execution.add_observer(observer)
    slaves = {s.name.decode(): s.index for s in execution.slave_infos()}
    assert set(slaves) == {"controller", "plant", "reference"}, slaves
    wanted = {("plant", c): None for c in CHANNELS}
    wanted.update({("reference", f"ref.{c}"): None for c in CHANNELS})
    for (component, variable) in wanted:
        refs = {v.name.decode(): v.reference for v in execution.slave_variables(slaves[component])}
        assert variable in refs, (component, variable)
        wanted[(component, variable)] = refs[variable]
    steps = int(round(STOP_TIME / STEP))
    samples = {k: np.empty(steps) for k in wanted}
    for i in range(steps):
        assert execution.step(), f"libcosim step {i} failed: {get_last_error_message()}"
        for (component, variable), vr in wanted.items():
            samples[(component, variable)][i] = observer.last_real_values(slaves[component], [vr])[0]
    return {f"{component}.{variable}": v for (component, variable), v in samples.items()}


@functools.lru_cache(maxsize=None)
def libcosim_peaks(name: str) -> dict[str, float]:
    """Peak errors of libcosim's run of the archive as written (run once per archive)."""
    with tempfile.TemporaryDirectory() as tmp:
        unpacked = Path(tmp) / Path(name).stem
        with zipfile.ZipFile(archive(name)) as z:
            z.extractall(unpacked)
        return peak_errors_pct(libcosim_run(unpacked))


@functools.lru_cache(maxsize=None)
def fmpy_peaks(name: str) -> dict[str, float]:
    """Peak errors of fmpy's `simulate_ssp` of the archive with its system-level set (run once
    per archive)."""
    from fmpy.ssp.simulation import simulate_ssp

    path = archive(name)
    result = simulate_ssp(str(path), stop_time=STOP_TIME, step_size=STEP,
                          parameter_set=parameter_set(path))
    return peak_errors_pct({n: result[n] for n in result.dtype.names if n != "time"})


@pytest.mark.parametrize("name", ARCHIVES)
def test_libcosim_runs_the_archive_as_written(name):
    check_against_paper_and_rust("libcosim", name, libcosim_peaks(name))


@pytest.mark.parametrize("name", ARCHIVES)
def test_fmpy_runs_the_archive_with_its_system_level_set(name):
    check_against_paper_and_rust("fmpy", name, fmpy_peaks(name))


@pytest.mark.parametrize("name", ARCHIVES)
def test_the_rust_host_runs_the_archive_within_the_paper(name):
    table, bounds = PAPER_TABLE[name]
    peaks = rust_peaks(name, "gauss-seidel")
    for c in CHANNELS:
        assert peaks[c] <= bounds[c], (name, c, peaks[c], f"paper's {table}", bounds[c])


@pytest.mark.parametrize("name", ARCHIVES)
def test_the_tools_agree(name):
    """fmpy, libcosim and the Rust host (with the master an SSP tool of this kind uses,
    `initialized-jacobi`) within TOOLS_AGREE_PP of each other on every channel's peak: what a
    user who moves the archive from one tool to another sees. fmpy's first step (every
    connector at 0.0, so the controller steps once on a zero state and the plant holds 0 rad/s
    for a step) is the largest part of the difference; the Gauss-Seidel master, one step of lag
    less, is printed beside them and not bounded."""
    runs = {
        "fmpy": fmpy_peaks(name),
        "libcosim": libcosim_peaks(name),
        "Rust initialized-jacobi": rust_peaks(name, "initialized-jacobi"),
    }
    gs = rust_peaks(name, "gauss-seidel")
    for c in CHANNELS:
        print(f"{name} {c:>5}: " + ", ".join(f"{t} {p[c]:.4f} %" for t, p in runs.items())
              + f"; Rust gauss-seidel {gs[c]:.4f} %")
    for c in CHANNELS:
        values = [p[c] for p in runs.values()]
        spread = max(values) - min(values)
        assert spread <= TOOLS_AGREE_PP, (name, c, {t: p[c] for t, p in runs.items()})
