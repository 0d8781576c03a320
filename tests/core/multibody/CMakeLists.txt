rs_test(multibody_test
  SOURCES aba_crosscheck_test.cc conservation_test.cc analytic_test.cc no_alloc_test.cc
  LINK rs_multibody rs_allocation_counter TIMEOUT 120)
