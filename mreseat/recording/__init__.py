"""ROS-free parts of the recorder (:mod:`mreseat.nodes.recorder_node`).

- :mod:`.mcap_append`: the message records appended to rosbags' open MCAP chunk directly
  (the same bag bytes as ``Writer.write``), with the fallback to ``Writer.write``;
- :mod:`.stamps`: where a serialized message's stamp sits (the bag's log time).
"""
