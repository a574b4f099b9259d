"""Closed-chain mechanisms (Ider): the 2-RPR planar parallel manipulator and the five-bar,
their constrained forward dynamics, singularity-robust inverse dynamics and the
consistent trajectory designer."""
