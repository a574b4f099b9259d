"""Conformance harness (issue 16, item 3): every FMU, FMI 2.0 and 3.0, in hosts that are
not our master, each in processes of its own so that a host that dies is a failed
assertion, not a dead test run.

* **Fresh processes**: :data:`RUNS` runs of ``fmpy.simulate_fmu`` after ``import numpy``
  (as a user's script does), each in a new Python process, each exiting 0 with the
  results of every step. Before issue 16 ``SineTrajectory`` as FMI 3.0 aborted there
  7 times in 7 (``corrupted double-linked list``).
* **Random call sequences**: hypothesis drives each FMU, the pythonfmu and the native
  build, through random sequences of legal and illegal FMI calls (``call_sequences.py``:
  the FMI state machine, bad steps, unknown value references of every type, parameters
  after initialisation, sets after terminate), checking that the host lives, that each
  illegal call logs an error and the next step is refused, and that legal calls succeed.
  A refused non-step call returns OK in the pythonfmu builds (pythonfmu lets Python
  return nothing else) and Error in the native builds, every time.

* **No freed memory touched at exit**: such runs (FMI 2.0 and 3.0) and our master on a
  plain pythonfmu FMU, under valgrind's memcheck, report no invalid access from the FMUs'
  libraries. pythonfmu's library releases its freed interpreter state again at process
  exit unless our loader (``orchestrator/build/native/loader_common.h``) or our binding
  (``core/binding.py``) resets it first; that is what aborted, now and then, with
  ``corrupted double-linked list`` (1 run in 20 on a loaded machine).

The fast subset runs ``SineTrajectory`` and ``CompliantSurface`` (both builds); the others
are slow.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import fmpy
import pytest
from valgrind_log import invalid_accesses_in_fmu

from orchestrator.build.fmu_build import identifiers
from orchestrator.build.native_build import NATIVE

RUNS = 20
STEPS = 10
EXAMPLES = 50
FAST = ("SineTrajectory", "CompliantSurface")
EVERY_FMU = [name if name in FAST else pytest.param(name, marks=pytest.mark.slow)
             for name in identifiers()]
SEQUENCES = Path(__file__).with_name("call_sequences.py")

#: One run of a user's script: numpy first, then fmpy's simulate_fmu at the FMU's step.
DRIVER = """
import sys
import numpy
import fmpy
path, step, steps = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
result = fmpy.simulate_fmu(path, stop_time=steps * step, output_interval=step)
assert len(result) == steps + 1, len(result)
print("rows", len(result))
"""


def step_of(path: Path) -> float:
    """The FMU's sample time ``dT`` if it has one, else 1 ms."""
    variables = fmpy.read_model_description(str(path)).modelVariables
    return next((float(v.start) for v in variables if v.name == "dT"), 1e-3)


def fmu(version, name, fmu_paths, fmu3_paths) -> Path:
    return (fmu_paths if version == 2 else fmu3_paths)[name]


def by_speed(build: str, names) -> list:
    """``(build, name)`` parameters of the FMUs ``names``: slow but for :data:`FAST`."""
    return [pytest.param(build, name, id=f"{build}-{name}",
                         marks=() if name in FAST else pytest.mark.slow) for name in names]


#: The pythonfmu build of every FMU and the native build of every one with a native model.
EVERY_BUILD = by_speed("python", identifiers()) + by_speed("native", NATIVE)


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", EVERY_FMU)
def test_simulate_fmu_in_fresh_processes_exits_cleanly(version, name, fmu_paths, fmu3_paths):
    path = fmu(version, name, fmu_paths, fmu3_paths)
    command = [sys.executable, "-c", DRIVER, str(path), repr(step_of(path)), str(STEPS)]

    def run(_):
        return subprocess.run(command, capture_output=True, text=True, timeout=120)

    with ThreadPoolExecutor(max_workers=2) as pool:  # the machine's two cores
        results = list(pool.map(run, range(RUNS)))
    failures = [(r.returncode, r.stderr[-400:]) for r in results
                if r.returncode != 0 or r.stdout.split() != ["rows", str(STEPS + 1)]]
    assert not failures, f"{len(failures)} of {RUNS} runs failed: {failures[0]}"


@pytest.mark.fuzz
@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("build, name", EVERY_BUILD)
def test_random_call_sequences_never_crash_and_illegal_calls_are_refused(
        version, build, name, request):
    if build == "python":
        path = request.getfixturevalue("fmu_paths" if version == 2 else "fmu3_paths")[name]
    else:
        path = request.getfixturevalue("native_builds" if version == 2 else
                                       "native_builds3")[name][1]
    result = subprocess.run([sys.executable, str(SEQUENCES), str(path), str(version),
                             str(EXAMPLES)], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, (result.returncode, result.stdout[-3000:],
                                    result.stderr[-3000:])
    counts = {key: int(value) for value, key in re.findall(
        r"(\d+) (calls|steps taken|steps refused|illegal calls logged|illegal calls "
        r"returned Error)", result.stdout)}
    # the sequences did reach step mode, and did make illegal calls, in numbers
    assert counts["steps taken"] >= 20 and counts["steps refused"] >= 20, counts
    assert counts["illegal calls logged"] >= 100, counts
    # a refused call's status: always OK from pythonfmu, always Error from the native build
    returned_error = counts["illegal calls logged"] if build == "native" else 0
    assert counts["illegal calls returned Error"] == returned_error, counts


#: Hosts that exit after using pythonfmu libraries: fmpy's simulate_fmu of an FMI 2.0 and
#: an FMI 3.0 FMU of ours (our loader), and our master on a plain pythonfmu FMU (no loader:
#: core/binding.py resets its interpreter state).
EXITING_HOSTS = """
import sys
import numpy
import fmpy
from orchestrator.core.master import Master
from orchestrator.core.system import System
for path, step in zip(sys.argv[1:3], (1e-3, 1e-3)):
    print("rows", len(fmpy.simulate_fmu(path, stop_time=10 * step, output_interval=step)))
system = System("plain", step=1e-3, stop=0.01)
system.add("gain", sys.argv[3])
print("rows", len(Master(system.resolve()).run().time))
"""


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("valgrind") is None,
                    reason="valgrind is not installed (apt-get install valgrind)")
def test_no_freed_memory_is_touched_when_the_host_exits(fmu_paths, fmu3_paths,
                                                        plain_gain_fmu):
    command = ["valgrind", "--undef-value-errors=no", "--num-callers=12", sys.executable,
               "-c", EXITING_HOSTS, str(fmu_paths["CompliantSurface"]),
               str(fmu3_paths["CompliantSurface"]), str(plain_gain_fmu)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=900,
                            env={**os.environ, "PYTHONMALLOC": "malloc"})
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.split() == ["rows", "11"] * 3
    assert "ERROR SUMMARY" in result.stderr  # memcheck did run
    assert invalid_accesses_in_fmu(result.stderr) == []
