rs_test(gnc_test
  SOURCES allocation_test.cc closed_loop_test.cc controller_test.cc flight_plan_test.cc mixer_test.cc nav_error_test.cc
  LINK rs_gnc rs_allocation_counter
  TIMEOUT 120)
