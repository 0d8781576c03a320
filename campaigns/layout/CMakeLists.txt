# The campaign directory's layout (campaigns/layout/layout.h): names, paths, the campaign.json and
# journal readers, the plan.csv splitter and the one atomic file writer. Linked by rs_campaigns and by
# rs_reduce, which links nothing else of campaigns/ (docs/dev/campaign-contract.md).
rs_library(rs_campaigns_layout
  SOURCES layout.cc atomic_file.cc
  PUBLIC_LINK nlohmann_json::nlohmann_json
  PRIVATE_LINK fmt::fmt)
