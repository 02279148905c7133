cmake_minimum_required(VERSION 3.16)
project(rotorcm_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(service_msgs REQUIRED)

# The PyPI wheels export *__rosidl_generator_py targets whose include path points
# at the wheel build host (/opt/python/cp311-cp311/include/python3.11); clear it
# so generation does not fail with "includes non-existent path".
foreach(_dep std_msgs builtin_interfaces service_msgs)
  if(TARGET ${_dep}::${_dep}__rosidl_generator_py)
    set_target_properties(${_dep}::${_dep}__rosidl_generator_py
      PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "")
  endif()
endforeach()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/VibrationChunk.msg"
  "msg/ShaftReference.msg"
  "msg/Spectrum.msg"
  "msg/PoincareSection.msg"
  "msg/SpectralPeak.msg"
  "msg/FaultHypothesis.msg"
  "msg/FaultReport.msg"
  "msg/BearingCoefficients.msg"
  "srv/IdentifyBearing.srv"
  "srv/FitFaults.srv"
  DEPENDENCIES std_msgs builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
