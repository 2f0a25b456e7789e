#pragma once
// The small types of the scene model (engine/scene/scene.hpp) that code beside the scene
// reads without the whole model: points, where a value came from, the discretisation and
// the flaws (the links are built from these).
#include <array>
#include <string>

namespace htmsph {

using Vec2 = std::array<double, 2>;

/// Where a value came from: file and 1-based line (line 0: the command line, --set).
struct SourceRef {
  std::string file;
  int line = 0;
};

// ---------------------------------------------------------------- [discretisation]
enum class Lattice { square, hexagonal };
enum class KernelKind { cubic_spline, wendland_c2 };
enum class Precision { float64, float32 };
/// How particles meet curved walls: the lattice's staircase, or body-fitted layers
/// (engine/scene/fitted_points.hpp).
enum class WallFit { lattice, fitted };

struct Discretisation {
  double spacing = 0;          // dx (m)
  Lattice lattice = Lattice::square;
  KernelKind kernel = KernelKind::cubic_spline;
  double support_radius = 0;   // delta (m); the scene gives it in metres or as a factor of dx
  bool gradient_correction = true;
  Precision precision = Precision::float64;
  // the link data the F and momentum loops stream (W, dWx, dWy): float32 keeps float
  // copies beside the double masters (docs/PERFORMANCE.md, "Float link data")
  Precision link_precision = Precision::float64;
  double thickness = 1.0;      // out-of-plane thickness for volumes and masses (m)
  int boundary_layers = 1;     // particle layers that make up an outer boundary or hole wall
  WallFit walls = WallFit::lattice;
  int fitted_layers = 4;       // walls = fitted: the layers that follow each curved wall
  SourceRef where;
};

// ---------------------------------------------------------------- [[flaw]]
/// A pre-existing flaw: a segment that no link crosses.
struct Flaw {
  Vec2 start{0, 0}, end{0, 0};  // (m)
  SourceRef where;
};

}  // namespace htmsph
