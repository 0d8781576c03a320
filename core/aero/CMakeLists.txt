# Aerodynamics: airfoil tables, blade elements, dynamic inflow, ground effect, interference, fuselage drag.
rs_library(rs_aero
  SOURCES airfoil_table.cc blade_element.cc descent.cc inflow.cc fuselage_drag.cc
  PUBLIC_LINK Eigen3::Eigen)
# No errno from sqrt and no trapping floating-point exceptions (the library reads neither errno nor
# the FP flags; every value is unchanged, no reassociation): lets the element loops if-convert
# their selects and vectorise.
target_compile_options(rs_aero PRIVATE -fno-math-errno -fno-trapping-math)
