rs_test(config_units_test SOURCES units_test.cc LINK rs_config)
rs_test(config_loader_test SOURCES loader_test.cc LINK rs_config)
rs_test(config_schema_test SOURCES schema_test.cc LINK rs_config)
rs_test(config_display_unit_test SOURCES display_unit_test.cc LINK rs_config rs_random)
