"""Honest evaluation of every controller on what it was not tuned on (issue 13, part 3).

* :mod:`~mreseat_control.evaluation.cases`: the tuning set (the five excitations of
  ``mreseat compare-thesis --controllers``, seeds 0-9, the default occupant) and the
  held-out set (seeds 100-109, other bump durations, the Bell-412 rotor speed +-3 % and
  amplitudes x0.5 / x2, occupants of 55 and 98 kg, the 20 ms coil lag).
* :mod:`~mreseat_control.evaluation.controllers`: the one table of evaluated controllers
  (a new controller is one line), the limit reference (``limit``, or ``bound`` where no
  controller named ``limit`` is registered).
* :mod:`~mreseat_control.evaluation.statistics`: paired reductions against passive 0 A on
  the same seeds, the Student-t 95 % interval, the share of the limit.
* :mod:`~mreseat_control.evaluation.run`: every (case, seed) simulated, in a process pool.
* :mod:`~mreseat_control.evaluation.summary`: one row per (case, controller).
* :mod:`~mreseat_control.evaluation.table` and :mod:`~mreseat_control.evaluation.figures`:
  the printed table and the bar chart.
"""
