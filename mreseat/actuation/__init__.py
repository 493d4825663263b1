"""The fail-safe logic of the actuation path without ROS: watchdogs and the ramp to 0 A.

0 A is the fail-safe state of the seat (the passive, de-energised isolator). The coil driver
and the controller nodes are thin shells over these classes; each one says the bounded time
in which it reaches 0 A.
"""
