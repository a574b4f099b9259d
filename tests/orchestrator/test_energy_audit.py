"""Power bonds and the coupling energy audit: bookkeeping with a closed-form answer, the SSP
round trip of bonds, and the coupling PC keeping an unstable coupling stable."""
from pathlib import Path

import pytest

from orchestrator.build import package_fmus
from orchestrator.build.fmu_build import build_script
from orchestrator.core.errors import ConfigurationError
from orchestrator.core.master import Master
from orchestrator.core.system import System
from orchestrator.io.ssp import open_ssp, write_ssp
from orchestrator.studies.energy_audit import EnergyAudit, audit_extensions

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def spring_fmu(tmp_path_factory):
    return build_script(HERE / "test_fmus" / "spring_fmu.py", tmp_path_factory.mktemp("spring"))


@pytest.fixture(scope="module")
def delay_fmu(tmp_path_factory):
    return build_script(HERE / "test_fmus" / "delay_fmu.py", tmp_path_factory.mktemp("delay"))


@pytest.fixture(scope="module")
def mass_fmu(tmp_path_factory):
    return build_script(HERE / "test_fmus" / "mass_fmu.py", tmp_path_factory.mktemp("mass"))


def delayed_spring(spring_fmu, delay_fmu, k=100.0, V=0.2, h=0.01, n=200) -> System:
    """A constant-velocity source pushing an ideal spring, the spring's force reaching the
    source one step late (through a sample-and-hold)."""
    system = System("delayed-spring", step=h, stop=n * h, resolver=package_fmus)
    system.add("source", "LineTrajectory", {"profile": 3, "duration": 10 * n * h,
                                            "coefficient[2]": V})
    system.add("spring", str(spring_fmu), {"k": k})
    system.add("delay", str(delay_fmu))
    system.connect("source.v_d[1]", "spring.v")
    system.connect("spring.f", "delay.u")
    system.connect("delay.y", "source.f_fb[1]")
    system.bond("push", effort=("spring.f", "source.f_fb[1]"),
                flow=("source.v_d[1]", "spring.v"), into="effort",
                description="the source pushes the spring")
    return system


def test_a_one_step_delay_and_the_hold_generate_energy_in_closed_form(built_fmus,
                                                                     spring_fmu, delay_fmu):
    """Jacobi: the spring holds v = V while its force rises from k V k h to k V (k+1) h,
    the source holds the delayed force k V (k-1) h: over n steps the spring receives
    k V^2 h^2 n^2 / 2 (its stored energy), the source delivers k V^2 h^2 (n-1)(n-2)/2, and
    the coupling generates k V^2 h^2 (3 n / 2 - 1)."""
    k, V, h, n = 100.0, 0.2, 0.01, 200
    system = delayed_spring(spring_fmu, delay_fmu, k, V, h, n)
    system.algorithm = "jacobi"
    results = audited_run(system)
    audit = results.info["coupling_energy"]["push"]
    unit = k * V**2 * h**2
    assert audit["generated"] == pytest.approx(unit * (1.5 * n - 1), rel=1e-12)
    assert audit["entering"] == pytest.approx(unit * n**2 / 2, rel=1e-12)
    assert audit["entering"] == pytest.approx(results["spring.energy"][-1], rel=1e-12)
    assert audit["leaving"] == pytest.approx(unit * (n - 1) * (n - 2) / 2, rel=1e-12)
    assert audit["convention"] == "P = f . v_d[1], positive into spring"
    assert results.info["coupling_energy_series"]["push"][-1] == audit["generated"]


def test_gauss_seidel_cancels_the_delay_and_leaves_the_hold(built_fmus, spring_fmu,
                                                            delay_fmu):
    """The source has direct feedthrough (its virtual power), so Gauss-Seidel has it take
    its sample after the delay, on the delay's fresh output: the audit sees the spring's
    force at the start of each step, and only the hold generates energy, k V^2 h^2 / 2 per
    step. (The observers see a feedthrough component's inputs when it takes its sample;
    its state then advances on them in the next step: the source's own meter integrates
    each force one step later than the audit books it, docs/energy-audit.md.)"""
    k, V, h, n = 100.0, 0.2, 0.01, 200
    results = audited_run(delayed_spring(spring_fmu, delay_fmu, k, V, h, n))
    audit = results.info["coupling_energy"]["push"]
    assert audit["generated"] == pytest.approx(0.5 * k * V**2 * h**2 * n, rel=1e-12)
    assert audit["leaving"] == pytest.approx(k * V**2 * h**2 * n * (n - 1) / 2, rel=1e-12)


def audited_run(system: System, pc: bool = False):
    """A run with the energy audit (and the coupling PC if ``pc``) plugged into the master."""
    system.resolve()
    return Master(system, **audit_extensions(system, pc)).run()


def oscillator(mass_fmu, spring_fmu, h) -> System:
    """Mass and spring coupled explicitly: explicit Euler on an oscillator, whose energy
    grows by the factor (1 + (omega h)^2) every step (omega = 10 rad/s here)."""
    system = System("oscillator", step=h, stop=10.0, resolver=package_fmus)
    system.add("mass", str(mass_fmu), {"m": 1.0, "v0": 1.0})
    system.add("spring", str(spring_fmu), {"k": 100.0})
    system.connect("mass.v", "spring.v")
    system.connect("spring.f", "mass.f")
    system.bond("spring", effort=("spring.f", "mass.f"), flow=("mass.v", "spring.v"))
    return system


def test_the_audit_finds_the_energy_an_explicit_coupling_creates(built_fmus, mass_fmu,
                                                                  spring_fmu):
    """Mass and spring each stepped on the other's held value: the total energy grows by
    h^2 (k v^2 + f^2 / m) / 2 a step, all of it generated by the coupling."""
    plain = audited_run(oscillator(mass_fmu, spring_fmu, 0.01))
    total = plain["mass.energy"] + plain["spring.energy"]
    assert total[-1] > 100 * total[0]  # unstable
    generated = plain.info["coupling_energy"]["spring"]["generated"]
    assert generated == pytest.approx(total[-1] - total[0], rel=1e-9)


def test_the_coupling_pc_keeps_the_unstable_coupling_passive(built_fmus, mass_fmu,
                                                             spring_fmu):
    """Without the PC the energy grows 10^4-fold over 10 s (previous test); with it the
    total energy stays within 7 % of the initial 0.5 J, ends within 2 %, and the
    coupling's net generation stays below 1 % of it (the carried-over deficit)."""
    results = audited_run(oscillator(mass_fmu, spring_fmu, 0.01), pc=True)
    total = results["mass.energy"] + results["spring.energy"]
    audit = results.info["coupling_energy"]["spring"]
    assert audit["pc_active_steps"] > 0
    assert total.max() <= 1.07 * total[0] and total[-1] <= 1.02 * total[0]
    assert audit["generated"] <= 0.01 * total[0]


def test_bonds_survive_the_ssp_round_trip(built_fmus, spring_fmu, delay_fmu, tmp_path):
    system = delayed_spring(spring_fmu, delay_fmu).resolve()
    path = write_ssp(system, tmp_path / "bond.ssp")
    with open_ssp(path) as loaded:
        assert loaded.bonds == system.bonds
        results = audited_run(loaded)
    assert results.info["coupling_energy"]["push"]["generated"] > 0


def test_bad_bonds_are_refused(built_fmus, spring_fmu, delay_fmu):
    system = delayed_spring(spring_fmu, delay_fmu)
    with pytest.raises(ConfigurationError, match="must take the flow"):
        system.bond("wrong", effort=("spring.f", "source.f_fb[1]"),
                    flow=("source.v_d[1]", "delay.u"))
    with pytest.raises(ConfigurationError, match="into = 'up' is not one of: effort, flow"):
        system.bond("up", effort=("spring.f", "source.f_fb[1]"),
                    flow=("source.v_d[1]", "spring.v"), into="up")
    system.bond("ghost", effort=("spring.g", "source.f_fb[1]"), flow=("source.v_d[1]", "spring.v"))
    with pytest.raises(ConfigurationError, match="bond 'ghost'"):
        system.resolve()
    with pytest.raises(ConfigurationError, match="declares no power bond"):
        EnergyAudit(System("none", 0.1, 0.1, resolver=package_fmus)
                    .add("s", "CompliantSurface").resolve())


@pytest.mark.slow
def test_scenario_bonds_on_the_command_line(built_fmus, tmp_path, capsys):
    from orchestrator.cli import main
    assert main(["show", "force-case2"]) == 0
    assert ("contact: effort surface.f -> arm.f_ext, flow arm.v -> surface.v x3; "
            "P = f . v, positive into surface") in capsys.readouterr().out
    out = tmp_path / "run"
    assert main(["run", "force-case2", "--stop", "0.8", "--coupling-pc", "--quiet",
                 "--out", str(out)]) == 0
    import json
    summary = json.loads((out / "summary.json").read_text())
    contact = summary["coupling_energy"]["contact"]
    assert contact["pc_active_steps"] > 0 and contact["generated"] < 0
    assert "coupling_energy.png" in summary["plots"]
    assert main(["run", "surface-probe", "--energy-audit", "--quiet",
                 "--out", str(tmp_path / "none")]) == 2
    assert "declares no power bond" in capsys.readouterr().err
