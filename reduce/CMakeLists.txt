# reduce: summary table, landing ellipses, containment, requirements, clearance, statistics, report
# (docs/reduce.md). FCL comes from Debian's libfcl-dev (CMake config "fcl", imported target "fcl").
find_package(fcl REQUIRED CONFIG)
rs_library(rs_reduce
  SOURCES stats.cc geometry.cc clearance.cc reduce.cc analysis.cc analysis_check.cc results_json.cc summary_file.cc synthetic.cc report.cc
          display.cc tail_bounds.cc terminal_summary.cc terrain_underlay.cc
  PUBLIC_LINK rs_output rs_config Eigen3::Eigen nlohmann_json::nlohmann_json
  # campaigns/ only through its layout library (names, paths, readers, the atomic writer).
  PRIVATE_LINK rs_campaigns_layout rs_scenario rs_environment rs_math rs_version TBB::tbb Boost::boost fcl fmt::fmt hdf5::hdf5)

# The report page is kept as HTML and embedded into the library at configure time.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report_page.html)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/report_page.html RS_REPORT_PAGE)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/report_page.cc.tmp
  "// Generated from reduce/report_page.html by reduce/CMakeLists.txt.\n"
  "#include \"reduce/report.h\"\n"
  "namespace rotorsweep::reduce {\n"
  "const char* ReportPageTemplate() {\n  static const char* const page = R\"RSPAGE(${RS_REPORT_PAGE})RSPAGE\";\n  return page;\n}\n"
  "}  // namespace rotorsweep::reduce\n")
file(COPY_FILE ${CMAKE_CURRENT_BINARY_DIR}/report_page.cc.tmp ${CMAKE_CURRENT_BINARY_DIR}/report_page.cc ONLY_IF_DIFFERENT)
target_sources(rs_reduce PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/report_page.cc)
target_compile_definitions(rs_reduce PRIVATE RS_WEB_MODULES="${PROJECT_SOURCE_DIR}/third_party/web/node_modules")
