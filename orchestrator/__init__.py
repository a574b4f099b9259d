"""Loading, wiring, stepping and recording of manipulator-cosim co-simulations.

Modules: :mod:`~orchestrator.fmu_build` (build the package's FMUs),
:mod:`~orchestrator.validation`, :mod:`~orchestrator.fmu_interface` (what a model
description declares), :mod:`~orchestrator.system` (the Python builder of a system),
:mod:`~orchestrator.ssp` (SSP 1.0 read/write), :mod:`~orchestrator.ordering` (step order
from direct feedthrough), :mod:`~orchestrator.binding` (batched FMI 2.0 calls),
:mod:`~orchestrator.master` (the co-simulation master), :mod:`~orchestrator.recorder`,
:mod:`~orchestrator.run` (a run into results.csv, summary.json and plots),
:mod:`~orchestrator.scenarios` and :mod:`~orchestrator.cli`.
"""
