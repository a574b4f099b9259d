"""The FMU definitions of manipulator-cosim: one pythonfmu slave script per FMU.

:data:`FMU_SCRIPTS` maps each FMU's model identifier to its script. Scripts have unique
file names (pythonfmu imports a script as a top-level module by its file name, so two
FMUs built from scripts of the same name would collide in one process).
"""
FMU_SCRIPTS = {
    "CompliantSurface": "compliant_surface_fmu.py",
    "LineTrajectory": "line_trajectory_fmu.py",
    "ClosedChainPlant": "closed_chain_plant_fmu.py",
    "SingularityRobustID": "singularity_robust_id_fmu.py",
    "FlexibleLinkPlant": "flexible_link_plant_fmu.py",
    "TipPDController": "tip_pd_fmu.py",
    "HubPDController": "hub_pd_fmu.py",
    "PassivityTwoPort": "passivity_two_port_fmu.py",
    "SineTrajectory": "sine_trajectory_fmu.py",
    "AnthropomorphicArm": "anthropomorphic_arm_fmu.py",
    "PassivityForceController": "passivity_force_controller_fmu.py",
}
