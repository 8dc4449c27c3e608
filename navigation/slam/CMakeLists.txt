# navigation/slam — landmark SLAM (issue 4): GPF (paper) + EKF baseline, correspondence-graph
# association, odometry prediction, evaluation helpers.
add_library(bisnav_slam STATIC
  rigid_fit.cpp
  correspondence.cpp
  odometry_prediction.cpp
  gpf.cpp
  gpf_projection.cpp
  gpf_global.cpp
  ekf_slam.cpp
  slam_metrics.cpp
)
target_link_libraries(bisnav_slam PUBLIC bisnav_core PRIVATE bisnav_warnings)
