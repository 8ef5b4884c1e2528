"""Open-loop excitations and tight reference solutions that the plant models are verified on.

Shared by the model tests and the integrator benchmark, so that a benchmark's accuracy figure is
measured on exactly the runs the tests hold the model to.
"""
