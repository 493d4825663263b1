"""mreseat_plant: ROS-free physics of the seated occupant on an MRE seat suspension.

Sub-packages
------------
models      lumped-mass chains, the Wan & Schimmels seated human, 5-DOF and 6-DOF seats
mre         MRE material, magnetic circuit, isolator and the suspension at a current (ch. 4)
excitation  floor excitations (Bell-412 harmonics, noise, bump, sweep, records)
simulation  the one time-domain simulation core (thesis ch. 5)

Imports only :mod:`mreseat_core` and :mod:`mreseat_iso2631` (for run metrics).
"""

__version__ = "0.1.0"
