#include "optim/nlopt_info.hpp"

#include <nlopt.hpp>

namespace wr::optim {

std::string nlopt_version() {
  return "NLopt " + std::to_string(nlopt::version_major()) + "." + std::to_string(nlopt::version_minor()) + "." +
         std::to_string(nlopt::version_bugfix());
}

}  // namespace wr::optim
