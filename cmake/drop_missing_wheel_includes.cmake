# The ROS 2 wheels from PyPI export CMake targets whose include directories name the machine they
# were built on (/opt/python/...). CMake refuses imported targets with non-existent include paths,
# so after configuring, drop those entries from every imported target. Given to colcon as
# -DCMAKE_PROJECT_INCLUDE; changes no installed file. A no-op on a normal (apt) ROS 2 install.
function(garrt_drop_missing_wheel_includes dir)
  get_property(targets DIRECTORY "${dir}" PROPERTY IMPORTED_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(includes ${target} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT includes)
      continue()
    endif()
    set(kept "")
    foreach(path IN LISTS includes)
      if(path MATCHES "^/opt/python/" AND NOT EXISTS "${path}")
        continue()
      endif()
      list(APPEND kept "${path}")
    endforeach()
    set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${kept}")
  endforeach()
  get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(subdir IN LISTS subdirs)
    garrt_drop_missing_wheel_includes("${subdir}")
  endforeach()
endfunction()

cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL garrt_drop_missing_wheel_includes ${CMAKE_SOURCE_DIR})
