# Configuration: units, JSON loading (includes, merging, --set, provenance), the option schema.
rs_library(rs_config
  SOURCES units.cc text.cc error.cc loader.cc schema.cc display_unit.cc
  PUBLIC_LINK nlohmann_json::nlohmann_json
  PRIVATE_LINK fmt::fmt)
