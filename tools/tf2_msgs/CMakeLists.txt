# The standard tf2_msgs/msg/TFMessage interface (ROS 2's own definition, one line), for a venv of the
# Jazzy pip wheels, which have no tf2_msgs. tools/setup.sh builds it into .venv only when no tf2_msgs
# is installed; a native Jazzy workspace uses its own (tools/ holds a COLCON_IGNORE).
cmake_minimum_required(VERSION 3.8)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
