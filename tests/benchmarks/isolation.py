"""The cost of ``--isolate`` (issue 18): ``python tests/benchmarks/isolation.py [--quick]``.

Not collected by pytest. Our master on a chain of four do-nothing pythonfmu FMUs
(``noop_fmu.py``), per FMU and step, in one process and with every FMU in a worker process
of its own (each set, step and get a round trip through a pipe): both measured in this
run, best of three, and their difference, the per-step cost of isolating one FMU.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1]))

from run import build_noop, noop_chain  # noqa: E402

from orchestrator.core.master import Master  # noqa: E402


def us_per_fmu_step(path: Path, steps: int, isolate: bool, chain: int = 4) -> float:
    results = Master(noop_chain(path, steps, chain), isolate=isolate).run()
    return results.info["wall_time_s"] / (steps * chain) * 1e6


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps (a smoke run)")
    steps = 500 if parser.parse_args(argv).quick else 5000
    with tempfile.TemporaryDirectory() as folder:
        noop = build_noop(Path(folder))
        alone = min(us_per_fmu_step(noop, steps, False) for _ in range(3))
        isolated = min(us_per_fmu_step(noop, steps, True) for _ in range(3))
    print(f"per FMU and step: {alone:.1f} us in one process, {isolated:.1f} us isolated: "
          f"+{isolated - alone:.1f} us for each isolated FMU (ratio {isolated / alone:.1f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
