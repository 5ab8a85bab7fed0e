"""Wall-clock throughput of the fmpy-driven closed loop, for `rapier-plant bench`: fmpy as the
co-simulation master drives FtStaController.fmu around the Python test plant (quadrotor.py)
through the paper-fault scenario, with the master of the cross-tool test (reused, not copied).

    .venv/bin/python tests/python/bench_fmpy.py [--fmu PATH] [--duration S]

Prints one JSON object on its last line: simulated_s, wall_s, steps. Not a pytest module (its
name does not start with test_).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import fmpy  # noqa: E402

import ftsta  # noqa: E402
from test_cross_tool_paper_fault import load_scenario, python_master  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", help="FMU file [default: $FTSTA_FMU, else target/fmu]")
    ap.add_argument("--duration", type=float, help="simulated time, s [default: the scenario's]")
    args = ap.parse_args()
    if args.fmu:
        os.environ["FTSTA_FMU"] = args.fmu
    fmu = str(ftsta.fmu_file())
    scenario = load_scenario()
    if args.duration is not None:
        if not args.duration > 0:
            ap.error(f"--duration {args.duration}: allowed (0, inf) s")
        scenario["duration"] = args.duration
    md = fmpy.read_model_description(fmu)
    with tempfile.TemporaryDirectory() as tmp:
        unzipdir = fmpy.extract(fmu, unzipdir=tmp)
        t0 = time.perf_counter()
        times, _rows = python_master(md, unzipdir, scenario)
        wall = time.perf_counter() - t0
    steps = len(times)
    print(json.dumps({"simulated_s": steps * scenario["step"], "wall_s": wall, "steps": steps}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
