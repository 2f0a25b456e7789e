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
  static const std::vector<std::string> names{
      "u_x",      "u_y",      "v_x",     "v_y", "sigma_xx", "sigma_yy", "sigma_xy",
      "sigma_zz", "sigma_1",  "sigma_2", "tau_max", "p", "T", "D"};
  return names;
}

}  // namespace htmsph
