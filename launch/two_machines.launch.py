"""Two simulated machines, each with its analyzer, in namespaces machine1 and machine2
(+ one recorder for both with record:=true).

    ros2 launch rotorcm two_machines.launch.py fault1:=unbalance fault2:=ball_waviness
    ros2 launch rotorcm two_machines.launch.py --show-args

The same description without ROS launch: ``rotorcm launch two_machines fault1:=...``.
Arguments and nodes are defined once, in rotorcm/apps/launch_files.py
(DESCRIPTIONS["two_machines"]); this file turns them into launch actions.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from rotorcm.apps.launch_files import DESCRIPTIONS, node_kwargs

DESCRIPTION = DESCRIPTIONS["two_machines"]


def _nodes(context, *args, **kwargs):
    """The nodes for the arguments' values, resolved at launch time."""
    values = {a.name: LaunchConfiguration(a.name).perform(context)
              for a in DESCRIPTION.arguments}
    return [Node(**node_kwargs(spec)) for spec in DESCRIPTION.specs(values)]


def generate_launch_description():
    """Declare the arguments, then start the nodes they describe."""
    return LaunchDescription([
        *(DeclareLaunchArgument(a.name, default_value=a.default, description=a.description,
                                choices=list(a.choices) or None)
          for a in DESCRIPTION.arguments),
        OpaqueFunction(function=_nodes),
    ])
