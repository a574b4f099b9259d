"""A plain pythonfmu FMU (built as a third party builds it, without our loader) run by our
master: the process exits touching no freed memory (core/binding.py resets pythonfmu's
interpreter state at exit, before that library's static destructor frees it)."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest
from valgrind_log import invalid_accesses_in_fmu

HOST = """
import sys
from orchestrator.core.master import Master
from orchestrator.core.system import System
system = System("plain", step=1e-3, stop=0.01)
system.add("gain", sys.argv[1])
print("rows", len(Master(system.resolve()).run().time))
"""


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("valgrind") is None,
                    reason="valgrind is not installed (apt-get install valgrind)")
def test_our_master_exits_cleanly_after_a_plain_pythonfmu_fmu(plain_gain_fmu):
    command = ["valgrind", "--undef-value-errors=no", "--num-callers=12", sys.executable,
               "-c", HOST, str(plain_gain_fmu)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=600,
                            env={**os.environ, "PYTHONMALLOC": "malloc"})
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.split() == ["rows", "11"]
    assert "ERROR SUMMARY" in result.stderr  # memcheck did run
    assert invalid_accesses_in_fmu(result.stderr) == []
