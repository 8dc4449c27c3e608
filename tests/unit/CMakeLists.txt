foreach(module core kinematics perception mapping slam planning avoidance control mission sim can laser runtime http ws cli)
  add_subdirectory(${module})
endforeach()
