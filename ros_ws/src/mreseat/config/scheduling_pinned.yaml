# The loop's three nodes share CPU 1, the streaming nodes CPU 0 (taskset), for a 2-CPU
# machine: the lock-step chain plant -> controller -> coil driver is serial, so one CPU
# loses no parallelism and each hop wakes a process on the same CPU instead of another's.
# Edit the CPU ids for your machine (os.cpu_count() - 1 is the last).
/**/plant:
  ros__parameters:
    cpu_affinity: [1]
/**/controller:
  ros__parameters:
    cpu_affinity: [1]
/**/coil_driver:
  ros__parameters:
    cpu_affinity: [1]
/**/recorder:
  ros__parameters:
    cpu_affinity: [0]
/**/excitation:
  ros__parameters:
    cpu_affinity: [0]
