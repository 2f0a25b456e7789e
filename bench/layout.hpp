#pragma once
// Bytes a step of the engine moves, from the data layout (docs/PERFORMANCE.md, "Data
// layout"): every array element a node reads or writes counted once per call, per-particle
// arrays at 8 B per double (2 B material, 1 B active, 8 B group bitmask), per-link arrays at
// their stored width (neighbour, twin 4 B; intact, mode 1 B; W, dWx, dWy, the diffusion
// factor c_k 8 B). This is what a sweep must move from memory at the least when the gathered
// neighbour values (j) hit cache: the numerator of the roofline (tools/roofline). Gathers that
// miss cache, write-allocate reads and the solver vectors of implicit methods are not
// counted, so the bound it gives is a lower bound on the time.
//
// The per-node figures follow the node bodies of engine/sim (mechanics/, fracture.cpp,
// seepage.cpp, thermal.cpp) for the explicit methods the whole-step benchmarks use.
namespace htmsph::bench {

struct NodeBytes {
  double per_link = 0;      // B per link
  double per_particle = 0;  // B per particle
  [[nodiscard]] double total(double n, double links) const {
    return per_link * links + per_particle * n;
  }
  NodeBytes& operator+=(const NodeBytes& o) {
    per_link += o.per_link;
    per_particle += o.per_particle;
    return *this;
  }
};

/// Which terms a scene's step holds.
struct StepTerms {
  bool mechanics = false;
  bool fracture = false;
  bool seepage = false;
  bool heat = false;
  bool hourglass = false;
  bool float_links = false;  // discretisation.link_precision = "float": W, dWx, dWy 4 B each
};

// kick_drift: kick (f 16, mass 8, active 1, v read and written 32) then drift (v 16,
// active 1, u read and written 32).
inline NodeBytes kick_drift_bytes() { return {0, 57 + 49}; }
// deformation_gradient (the record path): per link neighbour (4), intact (1), dWx, dWy (16;
// 8 in float) streamed; per particle pack_vector_gradient reads area, u (24) and writes the
// record (32), the kernel reads each record once (32), offsets (4), u_i (16) and writes F
// (32).
inline NodeBytes deformation_gradient_bytes(const StepTerms& t) {
  return {t.float_links ? 13.0 : 21.0, 24 + 32 + 32 + 4 + 16 + 32};
}
// stress: F (32), prestress (32), material (2), active (1), sigma and P written (64), the
// momentum kernel's Q = P B (B 32 read, Q 32 written); p and T (8 each) when coupled.
inline NodeBytes stress_bytes(const StepTerms& t) {
  return {0, 131 + 64 + (t.seepage ? 8.0 : 0.0) + (t.heat ? 8.0 : 0.0)};
}
// link_failure: per link neighbour, twin (8), intact (1), mode (1); per particle sigma (24),
// X, Y, u (32), tensile strength and cohesion (16), material (2), active (1). The damage pass
// runs only in a step that breaks a link (none in the benchmarks).
inline NodeBytes link_failure_bytes() { return {10, 75}; }
// momentum (kernels/momentum.cpp, the SIMD path with its records): per link intact (1),
// neighbour (4), dWx, dWy (16; 8 in float) and with the hourglass control W (8; 4). Per
// particle: pack_momentum reads area, Q, x = X + u (X, u 32), v, density, B, material (130;
// F 32 more with the hourglass control) and writes the record (16 doubles, 128; 24, 192);
// the kernel reads offsets (4), each record once (128; 192), P_i and B_i (64), volume and
// mass (16), and writes f (16).
inline NodeBytes momentum_bytes(const StepTerms& t) {
  const double grad = t.float_links ? 8.0 : 16.0, w = t.float_links ? 4.0 : 8.0;
  return t.hourglass ? NodeBytes{5 + grad + w, 162 + 192 + 4 + 192 + 64 + 32}
                     : NodeBytes{5 + grad, 130 + 128 + 4 + 128 + 64 + 32};
}
// kick: f (16), mass (8), active (1), v read and written (32).
inline NodeBytes kick_bytes() { return {0, 57}; }
// seepage, explicit: conductivity from damage (D, material read, kappa written: 18), the
// storage source from the strain and temperature increments (F 32, T 8, history read and
// written 32), the explicit link Laplacian (the record path: per link neighbour 4, intact 1,
// c_k 8; per particle pack_diffusion reads H, area, active, kappa, kappa_d (33) and writes
// the record (32), the step reads each record once (32), H_i, volume, capacity, source
// (32), fixed, active (2) and writes H (8): 139), the Darcy velocity (scalar_gradient's
// record path: per link neighbour 4, intact 1, dWx, dWy 16; per particle the packing reads
// H, area, active (17) and writes the record (32), the kernel reads the records (32),
// active (1) and writes grad H (16), then v_w = -kappa grad H reads it, kappa and writes v_w
// (40): 138).
inline NodeBytes seepage_bytes(const StepTerms& t) {
  const double source = (t.mechanics ? 32.0 + 16.0 : 0.0) + (t.heat ? 8.0 + 16.0 : 0.0);
  return {13 + 21, 18 + source + 139 + 138};
}
// heat, explicit: upwind advection by v_w when seepage runs (the operator's entries on the
// record path: per link neighbour 4, intact 1, c_k 8, the entry written 8, then one CSR
// substep reading the entry and neighbour 12: 33; per particle the packing reads X, Y,
// area, active (25) and writes the record (32), the entries read the records (32), v_w
// (16), rho_w c_w V (8) and write the diagonal (8), the substep reads T, the diagonal and
// the capacity and writes T (32): 153), the thermoelastic
// source (F 32, history read and written 16) with mechanics, the explicit link Laplacian
// (the record path: per link 13; per particle pack_diffusion reads T, area, active, lambda
// (25) and writes the record (32), the step reads the records (32), T_i, volume, capacity,
// source (32), fixed, active (2) and writes T (8): 131).
inline NodeBytes heat_bytes(const StepTerms& t) {
  NodeBytes b{13, 131};
  if (t.seepage) b += NodeBytes{33, 153};
  if (t.mechanics) b += NodeBytes{0, 48};
  return b;
}
// The stability guards' finite check after every step: u, v (32), p (8), T (8).
inline NodeBytes guard_bytes(const StepTerms& t) {
  return {0, (t.mechanics ? 32.0 : 0.0) + (t.seepage ? 8.0 : 0.0) + (t.heat ? 8.0 : 0.0)};
}

/// A whole step of the scene's nodes plus the guards.
inline NodeBytes step_bytes(const StepTerms& t) {
  NodeBytes b;
  if (t.mechanics) {
    b += kick_drift_bytes();
    b += deformation_gradient_bytes(t);
    b += stress_bytes(t);
    if (t.fracture) b += link_failure_bytes();
    b += momentum_bytes(t);
    b += kick_bytes();
  }
  if (t.seepage) b += seepage_bytes(t);
  if (t.heat) b += heat_bytes(t);
  b += guard_bytes(t);
  return b;
}

}  // namespace htmsph::bench
