// The fitting library reads roll histories through core's schema
// (core/io/history.hpp): t, theta, rate, cr and the flap columns, in radians.
#pragma once

#include "core/io/history.hpp"

namespace wr::fitting {

using RollHistory = wr::RollHistory;

/// Throws InputError naming the file and the problem (at least 20 rows).
inline RollHistory read_history(const std::filesystem::path& file) { return read_history_csv(file); }
inline RollHistory parse_history(const std::string& text, const std::string& name) {
  return parse_history_csv(text, name);
}

}  // namespace wr::fitting
