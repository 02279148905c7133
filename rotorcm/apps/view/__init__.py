"""``rotorcm view``: a Foxglove live view of the ROS graph or of a bag (issue 20).

- :mod:`~rotorcm.apps.view.derived`: plot-ready JSON records from the suite's messages
  (no ROS, no Foxglove);
- :mod:`~rotorcm.apps.view.bridge`: the Foxglove WebSocket server and its channels;
- :mod:`~rotorcm.apps.view.ros_source`: the ROS graph into the bridge (rclpy, raw CDR);
- :mod:`~rotorcm.apps.view.bag_source`: a bag into the bridge (replay, no ROS).
"""
