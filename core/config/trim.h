#pragma once
// Trim: the one blank-trimming helper of the kernel (header only, no dependencies), shared by the
// configuration loader (core/config/text.h) and the table readers of core/aero.
#include <string_view>

namespace rotorsweep::config {

/// Removes leading and trailing blanks (space, tab, CR, LF). The view is into `s`.
inline std::string_view Trim(std::string_view s) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

}  // namespace rotorsweep::config
