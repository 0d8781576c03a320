# The campaign directory's layout (campaigns/layout/layout.h): names, paths, the campaign.json and
# journal readers, the plan.csv splitter, the one atomic file writer, and the schema of campaign.json's
# /analysis section (its defaults are reduce's), and the campaign hash (campaign_hash.h: what defines
# the runs, what only reduces them; SHA-256 from OpenSSL's libcrypto, Debian libssl-dev). Linked by
# rs_campaigns and by rs_reduce, which links nothing else of campaigns/
# (docs/dev/campaign-contract.md).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
rs_library(rs_campaigns_layout
  SOURCES layout.cc atomic_file.cc analysis_schema.cc sha256.cc campaign_hash.cc
  PUBLIC_LINK rs_config nlohmann_json::nlohmann_json
  PRIVATE_LINK OpenSSL::Crypto fmt::fmt)
