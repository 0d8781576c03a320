rs_test(gnc_test
  SOURCES allocation_test.cc closed_loop_test.cc controller_test.cc ekf_test.cc flight_plan_test.cc mixer_test.cc nav_error_test.cc
  LINK rs_gnc rs_allocation_counter
  TIMEOUT 120)
# The EKF in the closed loop: NEES/NIS Monte Carlo of a hover, the Flight-59 template on the
# estimate (whole simulator, so its own executable).
rs_test(gnc_ekf_consistency_test
  SOURCES ekf_consistency_test.cc
  LINK rs_scenario rs_sim Boost::boost rs_allocation_counter
  TIMEOUT 300)
