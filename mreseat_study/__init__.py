"""Studies across occupants, flights and designs (``mreseat sweep``), ROS-free (layer 4).

:mod:`~mreseat_study.schema` (the study file), :mod:`~mreseat_study.cases` (grid, list,
Latin hypercube), :mod:`~mreseat_study.build` (a case's excitation, plant and controller, shared
with ``mreseat simulate``), :mod:`~mreseat_study.run_case` (one case, one row),
:mod:`~mreseat_study.engine` (one process, process pool, Dask), :mod:`~mreseat_study.table`
(Parquet/CSV parts, compaction, resume), :mod:`~mreseat_study.sweep` (the whole run),
:mod:`~mreseat_study.summary` and :mod:`~mreseat_study.report` (figures, worst cases).
"""
