"""Bad input on the command line is a clear refusal before anything runs, never a
traceback: every ``--set`` of every scenario's design, system and component parameters
with a fixed list of bad values, and the run options, through ``mcosim``'s main function
in-process (nothing is run: a value that is accepted reaches a stand-in for the run)."""
import contextlib
import copy
import functools
import io

import pytest

import orchestrator.cli as cli
import orchestrator.runs.run as run_module
from orchestrator.build import fmu_build
from orchestrator.core import fmu_interface
from orchestrator.scenarios import SCENARIOS, Scenario

pytestmark = pytest.mark.fuzz

LONG = "9" * 50_000 + "x" * 50_000  # a 100 kB value
#: Values no number, integer, boolean or enumeration takes: always refused, except by a
#: String variable.
REFUSED = ["abc", "nan", "-nan", "inf", "-inf", LONG, ""]
#: Values some variables take: refused cleanly or accepted.
EITHER = ["0", "-1", "1e308", "-1e308", "1e-320", "2.5", "true", "4294967296"]


@pytest.fixture
def no_run(monkeypatch):
    """The run replaced by a stand-in that records the accepted systems; the FMUs' files
    and interfaces read once, each scenario built once per set of design values (a
    copy each time)."""
    accepted = []
    monkeypatch.setattr(cli, "parser", functools.lru_cache(None)(cli.parser))
    build = functools.lru_cache(None)(
        lambda scenario, values, _build=Scenario.system: _build(scenario, **dict(values)))
    monkeypatch.setattr(Scenario, "system", lambda scenario, **values: copy.deepcopy(
        build(scenario, tuple(sorted(values.items())))))

    def execute(system, out, *args, **kwargs):
        accepted.append(system)
        return {"plots": [], "status": "completed", "figures": {}}
    monkeypatch.setattr(run_module, "execute", execute)
    current = functools.lru_cache(None)(
        lambda names, out, fmi_version: fmu_build.ensure_fmus(list(names), out,
                                                              fmi_version=fmi_version))
    monkeypatch.setattr(fmu_build.PackageFmus, "__call__", lambda self, reference,
                        fmi_version=2: current((reference,), self.fmu_dir,
                                               fmi_version)[reference])
    monkeypatch.setattr(fmu_interface.FmuInterface, "read", functools.lru_cache(None)(
        fmu_interface.FmuInterface.read))
    return accepted


def mcosim(*argv):
    """``(exit status, stderr)`` of ``mcosim argv``, in this process."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            status = cli.main(list(argv))
        except SystemExit as exit:  # argparse's refusals
            status = exit.code
    return status, err.getvalue()


def settable(scenario):
    """``(name, FMI type or None)`` of every name ``--set`` takes on ``scenario``: its
    design parameters, system parameters and the components' settable variables that no
    system parameter or the step drives."""
    system = scenario.system().resolve()
    driven = {t for p in system.parameters.values() for t in p.targets} | \
        set(system.step_targets)
    connected = {c.destination for c in system.connections}
    names = [(p.name, None) for p in scenario.design_parameters]
    names += [(name, None) for name in system.parameters]
    for component, interface in system.interfaces.items():
        for variable, port in interface.ports.items():
            reference = f"{component}.{variable}"
            if port.shape is None and reference not in driven and (
                    port.causality in ("parameter", "structuralParameter")
                    or port.causality == "input" and reference not in connected):
                names.append((reference, port.type))
    return names


def assert_refused_or_accepted(scenario, parameters, values, accepted, out) -> int:
    """Run ``mcosim run scenario --set parameter=value`` for each of ``parameters``
    (``(name, type)``) and ``values``: a value of :data:`REFUSED` (but to a String) is
    refused with exit 2 and a short message naming the setting, one of :data:`EITHER`
    refused so or accepted (the run starts). Returns the number of cases."""
    cases = 0
    for parameter, kind in parameters:
        for value in values:
            if kind == "String" and value in REFUSED:
                continue
            before = len(accepted)
            status, err = mcosim("run", scenario, "--set", f"{parameter}={value}", "--quiet",
                                 "--out", str(out))
            cases += 1
            if len(accepted) > before:  # accepted: the run would have started
                assert value in EITHER or kind == "String", (parameter, value)
                assert status == 0
                continue
            assert status == 2, (parameter, value[:40], err[-2000:])
            assert "Traceback" not in err
            assert f"--set {parameter}=" in err, (parameter, value[:40], err)
            assert len(err) < 1000, (parameter, len(err))  # a long value is shortened
    return cases


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_every_bad_set_value_is_a_named_refusal(built_fmus, no_run, tmp_path, name):
    """Every parameter with the values nothing numeric takes; the system and component
    parameters also with those some take (the design parameters' are builds of the
    scenario: the slow test below)."""
    parameters = settable(SCENARIOS[name])
    design = {p.name for p in SCENARIOS[name].design_parameters}
    cases = assert_refused_or_accepted(name, parameters, REFUSED, no_run, tmp_path / "out")
    cases += assert_refused_or_accepted(name, [p for p in parameters if p[0] not in design],
                                        EITHER, no_run, tmp_path / "out")
    assert cases > 10


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_design_parameters_with_values_some_take(built_fmus, no_run, tmp_path, name):
    design = [(p.name, None) for p in SCENARIOS[name].design_parameters]
    assert_refused_or_accepted(name, design, EITHER, no_run, tmp_path / "out")


@pytest.mark.parametrize("option, value, takes", [
    ("--step", "inf", "> 0"), ("--step", "nan", "> 0"), ("--step", "0", "> 0"),
    ("--step", "-1e-3", "> 0"), ("--step", "abc", "> 0"), ("--step", LONG, "> 0"),
    ("--stop", "inf", ">= 0"), ("--stop", "-inf", ">= 0"), ("--stop", "nan", ">= 0"),
    ("--stop", "-1", ">= 0"), ("--stop", "x", ">= 0"),
    ("--record-every", "0", "integer >= 1"), ("--record-every", "-3", "integer >= 1"),
    ("--record-every", "1.5", "integer >= 1"), ("--record-every", "inf", "integer >= 1"),
    ("--record-every", "nan", "integer >= 1"),
])
def test_every_bad_option_is_a_named_refusal(no_run, tmp_path, option, value, takes):
    status, err = mcosim("run", "surface-probe", f"{option}={value}", "--out", str(tmp_path))
    assert status == 2 and not no_run
    assert f"argument {option}: takes" in err and takes in err and len(err) < 1500


@pytest.mark.parametrize("options", [("--stop", "1e308"), ("--step", "1e-320"),
                                     ("--step", "1e-300", "--stop", "1e10")])
def test_steps_beyond_the_exact_count_are_refused(built_fmus, no_run, tmp_path, options):
    status, err = mcosim("run", "surface-probe", *options, "--quiet", "--out", str(tmp_path))
    assert status == 2 and not no_run
    assert "steps: the stop must be >= the start and at most 9007199254740992" in err


@pytest.mark.parametrize("value", REFUSED)
def test_analyze_refuses_every_bad_design_value(tmp_path, value):
    for parameter in [p.name for p in SCENARIOS["flexlink-pc"].design_parameters]:
        status, err = mcosim("analyze", "flexlink", "--set", f"{parameter}={value}",
                             "--out", str(tmp_path))
        assert status == 2 and f"--set {parameter}=" in err and len(err) < 1000, err
        assert "takes a finite number" in err
