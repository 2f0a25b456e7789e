// Names of the frame fields and monitor quantities, in one place for the parser, the
// writer and --help.
#include <string>
#include <vector>

#include "engine/scene/scene.hpp"

namespace htmsph {

const std::vector<std::string>& frame_field_names() {
  static const std::vector<std::string> names{"u",  "v",  "sigma", "p",     "T",
                                              "D",  "vw", "kappa", "active", "x"};
  return names;
}

const std::vector<std::string>& monitor_quantity_names() {
  static const std::vector<std::string> names{"ux",  "uy",  "vx", "vy", "sxx",     "syy",
                                              "sxy", "szz", "s1", "s2", "tau_max", "p",
                                              "T",   "D"};
  return names;
}

}  // namespace htmsph
