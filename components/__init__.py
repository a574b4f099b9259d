"""Models and algorithms of manipulator-cosim as plain Python (numpy/scipy, no FMI).

Each module implements one block of the source papers; the FMUs in ``fmus/`` are thin
wrappers that map FMI ports and parameters to these classes.
"""
