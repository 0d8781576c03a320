# Campaign tests: the schema and loader in-process; the runner through real `rotorsweep`
# processes with fault injection (ROTORSWEEP_FAULT_INJECT, docs/campaigns.md).
if(NOT TARGET rs_campaigns)
  return()
endif()
rs_test(camp_layout_test SOURCES layout_test.cc LINK rs_campaigns_layout)
rs_test(camp_schema_test SOURCES campaign_schema_test.cc LINK rs_campaigns)
rs_test(camp_bad_input_test SOURCES bad_input_test.cc LINK rs_campaigns TIMEOUT 120)
rs_test(camp_runner_test SOURCES runner_test.cc LINK rs_campaigns TIMEOUT 240)
add_dependencies(camp_bad_input_test rotorsweep)
add_dependencies(camp_runner_test rotorsweep)
rs_test(camp_hardening_test SOURCES hardening_test.cc LINK rs_campaigns TIMEOUT 300)
add_dependencies(camp_hardening_test rotorsweep)
