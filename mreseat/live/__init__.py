"""ROS-free parts of the Foxglove live view (:mod:`mreseat.nodes.foxglove_bridge_node`).

- :mod:`.channels`: which graph topics the bridge serves, each with its ``ros2msg`` schema
  text (the one the recorder embeds in the MCAP bags) and the QoS of the bridge's reader;
- :mod:`.watch_plan`: which topics the connected Foxglove clients watch, so the bridge reads
  from DDS only what someone looks at;
- :mod:`.forwarder`: the bounded queue between the DDS callbacks and the WebSocket server,
  counting what it drops and what fails.
"""
