// NLopt's version: proves the optimiser links (the tuning drivers come with issue 6).
#pragma once

#include <string>

namespace wr::optim {
std::string nlopt_version();
}  // namespace wr::optim
