"""The closed loop as an SSP in fmpy: the archives `cargo xtask fmu` writes (target/ssp/*.ssp:
controller, plant and reference FMUs, their connections and the scenario's parameter set)

- are valid against the SSP 1.0 schema files fmpy ships (SystemStructureDescription.xsd for the
  SSD, SystemStructureParameterValues.xsd for the parameter set), checked with lxml;
- run unchanged in fmpy's `simulate_ssp` (a Jacobi master: every connector starts at 0.0, all
  components step, then values move), and the result equals the Rust host's Jacobi SSP master
  (`rapier-plant ssp --master jacobi`) to 1e-9 on every connector at every step: the same FMU
  binaries driven by two independent masters (Python and Rust) through the C ABI, so any
  difference is a master or wiring difference, not rounding (the comparison is exact in
  practice; 1e-9 leaves room for a text round trip of the CSV, which is exact with `{:?}`);
- give roll, pitch, yaw and altitude peak tracking errors within 0.1 percentage point of the
  Rust Jacobi run's (the figure of merit of the paper's tables).
"""

from __future__ import annotations

import csv
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

import fmpy.ssp
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd

import ftsta

SSP_DIR = ftsta.REPO_ROOT / "target" / "ssp"
ARCHIVES = ["PaperFault.ssp", "PaperNominal.ssp", "RealisticFault.ssp"]
SCHEMA_DIR = Path(fmpy.ssp.__file__).parent / "schema"
CHANNELS = ["z", "phi", "theta", "psi"]


def archive(name: str) -> Path:
    p = SSP_DIR / name
    if not p.is_file():
        pytest.fail(f"no {p}: run `cargo xtask fmu` first", pytrace=False)
    return p


def schema(name: str) -> etree.XMLSchema:
    return etree.XMLSchema(etree.parse(str(SCHEMA_DIR / name)))


@pytest.mark.parametrize("name", ARCHIVES)
def test_archive_is_valid_against_the_ssp_schema(name):
    path = archive(name)
    ssd_schema = schema("SystemStructureDescription.xsd")
    ssv_schema = schema("SystemStructureParameterValues.xsd")
    with zipfile.ZipFile(path) as z:
        ssd = etree.fromstring(z.read("SystemStructure.ssd"))
        assert ssd_schema.validate(ssd), str(ssd_schema.error_log)
        ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}
        bindings = ssd.findall("ssd:System/ssd:ParameterBindings/ssd:ParameterBinding", ns)
        assert len(bindings) == 1, "one parameter set per scenario"
        ssv = etree.fromstring(z.read(bindings[0].get("source")))
        assert ssv_schema.validate(ssv), str(ssv_schema.error_log)
        # Every component's FMU is inside the archive.
        names = set(z.namelist())
        for c in ssd.findall("ssd:System/ssd:Elements/ssd:Component", ns):
            assert c.get("source") in names, c.get("source")
        # Component to component only: no system-level connectors.
        assert ssd.find("ssd:System/ssd:Connectors", ns) is None
        # Each component carries its part of the set again, names relative to it (what
        # libcosim applies): together exactly the system-level set.
        ns["ssv"] = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"

        def values(params, prefix=""):
            out = {}
            for p in params:
                (v,) = list(p)
                out[prefix + p.get("name")] = (etree.QName(v).localname, v.get("value"))
            return out

        system_set = values(ssv.findall("ssv:Parameters/ssv:Parameter", ns))
        component_sets = {}
        for c in ssd.findall("ssd:System/ssd:Elements/ssd:Component", ns):
            params = c.findall("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/"
                               "ssv:ParameterSet/ssv:Parameters/ssv:Parameter", ns)
            component_sets.update(values(params, c.get("name") + "."))
        assert component_sets == system_set, set(component_sets.items()) ^ set(system_set.items())
        assert len(system_set) > 20, len(system_set)


def parameter_set(path: Path):
    ssd = read_ssd(str(path))  # validates the SSD and the .ssv against the schema again
    return ssd.system.parameterBindings[0].parameterValues[0]


def rust_jacobi(path: Path, tmp_path: Path) -> dict[str, np.ndarray]:
    """`rapier-plant ssp FILE --master jacobi --out CSV` (the FMUs inside the archive are the
    release binaries whichever profile built the host)."""
    out = tmp_path / "jacobi.csv"
    cmd = [*ftsta.workspace_command("rapier-plant"), "ssp", str(path),
           "--master", "jacobi", "--stop-time", "10", "--step", "0.001", "--out", str(out)]
    done = subprocess.run(cmd, cwd=ftsta.REPO_ROOT, capture_output=True, text=True, timeout=1200)
    assert done.returncode == 0, done.stderr
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    return {h: data[:, i] for i, h in enumerate(header)}


def peak_errors_pct(columns) -> dict[str, float]:
    """Peak |reference - measured| of each channel as % of the reference's half range, over
    the rows (both runs are sampled identically)."""
    out = {}
    for c in CHANNELS:
        ref = np.asarray(columns[f"reference.ref.{c}"], dtype=float)
        meas = np.asarray(columns[f"plant.{c}"], dtype=float)
        half_range = (ref.max() - ref.min()) / 2
        out[c] = 100 * np.max(np.abs(ref - meas)) / half_range
    return out


def test_fmpy_runs_paper_fault_like_the_rust_jacobi_master(tmp_path):
    path = archive("PaperFault.ssp")
    result = simulate_ssp(str(path), stop_time=10.0, step_size=1e-3,
                          parameter_set=parameter_set(path))
    rust = rust_jacobi(path, tmp_path)
    assert len(result) == len(rust["time"]), (len(result), len(rust["time"]))
    np.testing.assert_allclose(result["time"], rust["time"], rtol=0, atol=1e-12)
    names = [n for n in result.dtype.names if n != "time"]
    assert set(names) == set(rust) - {"time"}, set(names) ^ (set(rust) - {"time"})
    worst = max(names, key=lambda n: np.max(np.abs(result[n] - rust[n])))
    diff = np.max(np.abs(result[worst] - rust[worst]))
    print(f"fmpy vs Rust Jacobi: largest difference {diff:.3e} ({worst}) over {len(names)} connectors")
    assert diff <= 1e-9, (worst, diff)

    fmpy_peaks = peak_errors_pct({n: result[n] for n in names})
    rust_peaks = peak_errors_pct(rust)
    for c in CHANNELS:
        print(f"{c:>5}: peak error fmpy {fmpy_peaks[c]:.4f} %, Rust Jacobi {rust_peaks[c]:.4f} %")
        assert abs(fmpy_peaks[c] - rust_peaks[c]) <= 0.1, (c, fmpy_peaks[c], rust_peaks[c])
    # The loop is closed: the fault-aware controller holds the paper-fault references (an open
    # or miswired loop diverges by metres/radians within the 10 s).
    for c in CHANNELS:
        assert fmpy_peaks[c] < 50.0, (c, fmpy_peaks[c])


@pytest.mark.parametrize("name", ["QuadrotorPlant.fmu", "Reference.fmu"])
def test_new_fmus_pass_fmpy_validation(name):
    from fmpy.validation import validate_fmu
    path = ftsta.REPO_ROOT / "target" / "fmu" / name
    if not path.is_file():
        pytest.fail(f"no {path}: run `cargo xtask fmu` first", pytrace=False)
    problems = validate_fmu(str(path))
    assert problems == [], problems
