#pragma once
// The Laplace-domain references of the radial validations, for the test suites: the
// Gaver-Stehfest inversion and the radial cooling (or heating) of a borehole wall in an
// infinite medium (Carslaw & Jaeger 13.5). One implementation, shared with `htmsph
// validate`: engine/validate/references.hpp.
#include "engine/validate/references.hpp"

namespace htmsph::test {

using htmsph::reference::borehole_wall_step;
using htmsph::reference::stehfest_invert;
using htmsph::reference::stehfest_weights;

}  // namespace htmsph::test
