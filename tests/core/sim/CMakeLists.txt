rs_test(sim_integrator_test SOURCES integrator_test.cc LINK rs_sim)
# System level: whole flights of the shipped templates (closed loop, integrators, rotor modes).
rs_test(sim_closed_loop_test SOURCES closed_loop_test.cc LINK rs_scenario rs_sim)
rs_test(sim_linearize_test SOURCES linearize_test.cc LINK rs_scenario rs_sim)
# Its own executable: it counts every heap allocation (tests/support/allocation_counter.h).
rs_test(sim_no_alloc_test SOURCES no_alloc_test.cc LINK rs_scenario rs_sim rs_allocation_counter)
# Blade flap hinges: classic flap dynamics on a rig (same functions as the simulator), scenarios.
rs_test(sim_flap_hinge_test SOURCES flap_hinge_test.cc LINK rs_scenario rs_sim)
# The rk4 step bound while standing on the feet.
rs_test(sim_contact_step_test SOURCES contact_step_test.cc LINK rs_scenario rs_sim)
# The drive train (battery, motor controllers, motors) in the closed loop.
rs_test(sim_drivetrain_test SOURCES drivetrain_test.cc LINK rs_scenario rs_sim)
# Control authority at the limits: thin air, fast descent (attitude before heave, thrust margin).
rs_test(sim_saturation_test SOURCES saturation_test.cc LINK rs_scenario rs_sim)
