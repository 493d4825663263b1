"""Reports of recorded or simulated runs: one self-contained HTML page and a Markdown summary.

One concept per module, all ROS-free (bags are read with rosbags through
:mod:`mreseat.bags`):

* :mod:`~mreseat.report.data`: a RUN (bag directory, bare ``.mcap``, saved offline ``.npz``)
  as arrays (:class:`RunData`);
* :mod:`~mreseat.report.analysis`: ISO 2631-1 per channel, the comparison between runs,
  transmissibility from the data beside the model's, the abnormal findings;
* :mod:`~mreseat.report.figures`: the figures (matplotlib PNG);
* :mod:`~mreseat.report.tables`, :mod:`~mreseat.report.html`, :mod:`~mreseat.report.markdown`:
  the tables and the two renderings; :mod:`~mreseat.report.extras`: sections a caller adds
  (the demo's thesis tables and figures);
* :mod:`~mreseat.report.writer`: :func:`write_report` / :func:`report_paths`.
"""

from mreseat.report.data import RunData, load_run, run_from_recording, run_from_saved
from mreseat.report.extras import ExtraFigure, Extras, ExtraTable, rows_table
from mreseat.report.writer import WrittenReport, report_paths, write_report

__all__ = ["ExtraFigure", "ExtraTable", "Extras", "RunData", "WrittenReport", "load_run",
           "report_paths", "rows_table", "run_from_recording", "run_from_saved",
           "write_report"]
