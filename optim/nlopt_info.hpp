// NLopt's version (printed by `wingrock version`).
#pragma once

#include <string>

namespace wr::optim {
std::string nlopt_version();
}  // namespace wr::optim
