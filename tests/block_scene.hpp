#pragma once
// The sweep tests' base scene: a 32-particle elastic block under a top traction, a case a
// fraction of a second; a traction of 1e13 Pa (boundary[1].value) inverts a particle at
// the first step (RunError, exit code 1).
#include <string>

namespace htmsph::test {

/// The block loaded for `steps` steps, its monitor "top" (uy, syy) every `monitor_every`
/// steps and a frame every `output_every`.
inline std::string block_scene(int steps, int monitor_every, int output_every) {
  return R"(title = "tiny block"
[domain]
width = "0.4 m"
height = "0.2 m"
[discretisation]
spacing = "0.05 m"
[materials.rock]
density = 2600
youngs_modulus = "3.6 GPa"
poisson_ratio = 0.3
[physics]
mechanics = true
[[boundary]]
region = "bottom"
field = "normal_displacement"
value = 0
[[boundary]]
region = "top"
field = "traction_y"
value = "1 MPa"
[[stage]]
name = "load"
kind = "loading"
steps = )" + std::to_string(steps) + R"(
viscous_damping = "2000 1/s"
[[monitor]]
name = "top"
point = [0.2, 0.175]
quantities = ["uy", "syy"]
every = )" + std::to_string(monitor_every) + R"(
[output]
every = )" + std::to_string(output_every) + "\n";
}

}  // namespace htmsph::test
