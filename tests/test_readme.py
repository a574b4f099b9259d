"""The README stays true: its FMU tables are what the FMUs declare, and CI runs its
quick start."""
import re
from pathlib import Path

from orchestrator.fmu_interface import FmuInterface

ROOT = Path(__file__).resolve().parents[1]


def test_fmu_tables_match_the_model_descriptions(package_fmus):
    text = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- fmus:begin[^>]*-->\n(.*?)\n<!-- fmus:end -->", text, re.S)
    assert block, "README has no generated FMU tables"
    expected = "\n\n".join(FmuInterface.read(p).markdown() for p in package_fmus.values())
    assert block.group(1).strip() == expected.strip()


def test_ci_runs_the_quick_start_commands():
    readme = (ROOT / "README.md").read_text()
    quick = re.search(r"## Quick start.*?```sh\n(.*?)```", readme, re.S).group(1).splitlines()
    assert len(quick) == 2
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    for command in quick:
        assert command in ci
