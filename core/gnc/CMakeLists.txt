# Built-in GNC ("simple controller"): flight-plan executor, cascaded controller, mixer and the
# navigation knowledge-error model, the error-state EKF and the estimation-error metrics. Plain structs in and out; no config or other kernel folders.
rs_library(rs_gnc
  SOURCES gnc_types.cc flight_plan.cc controller.cc mixer.cc nav_error.cc ekf.cc estimation_error.cc
  PUBLIC_LINK Eigen3::Eigen)
