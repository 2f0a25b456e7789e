#include "engine/sim/mechanics/surface_correction.hpp"

#include <algorithm>
#include <utility>

#include "engine/io/checkpoint_file.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/boundary.hpp"
#include "engine/sim/mechanics/stage_conditions.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/spans.hpp"

namespace htmsph {

namespace {

constexpr const char* kA[4] = {"qaxx", "qaxy", "qayx", "qayy"};
constexpr const char* kC[6] = {"qcx0", "qcx1", "qcx2", "qcy0", "qcy1", "qcy2"};
constexpr const char* kR[6] = {"rx0", "rx1", "rx2", "ry0", "ry1", "ry2"};

/// Why the scene cannot use the consistent surface, or nullptr.
const char* refusal(const Scene& scene) {
  // With the seepage's two-way Biot coupling (the strain rate in the pore-pressure equation
  // and the pore pressure in the stress) the Terzaghi column of tests/test_coupling.cpp
  // diverges while the same column without seepage is stable: its stable step is lower than
  // the engine's limit, which does not know it yet (docs/MECHANICS.md).
  const bool biot_two_way =
      scene.physics.seepage && scene.coupling.strain_storage && scene.coupling.biot_stress;
  if (!scene.discretisation.gradient_correction) {
    return "it builds on the gradient correction, which is off";
  }
  if (scene.physics.fracture) return "links that break in a run would leave its surface terms stale";
  if (biot_two_way) {
    return "with the two-way Biot coupling of seepage its stable step is lower than the "
           "engine's limit (the Terzaghi column diverges at cfl 0.42 with 5e-5 s seepage steps)";
  }
  return nullptr;
}

/// n_i l_i t of the particles of the open surfaces (the outer sides and the walls of the
/// holes open now, their length shared equally among their particles, as the loads are),
/// and which particles lie on them.
void surface_shares(const Scene& scene, const SimState& state, std::span<const std::string> opened,
                    std::vector<double>& nx, std::vector<double>& ny,
                    std::vector<std::uint8_t>& on_surface) {
  const Particles& P = state.particles;
  nx.assign(P.n, 0.0);
  ny.assign(P.n, 0.0);
  on_surface.assign(P.n, 0);
  std::vector<std::pair<std::string, const Hole*>> surfaces{
      {"left", nullptr}, {"right", nullptr}, {"bottom", nullptr}, {"top", nullptr}};
  for (const Hole& h : scene.domain.holes) {
    const bool open = h.excavate_at.empty() ||
                      std::find(opened.begin(), opened.end(), h.name) != opened.end();
    if (open) surfaces.emplace_back("wall:" + h.name, &h);
  }
  for (const auto& [region, hole] : surfaces) {
    const int bit = state.groups.bit(region);
    if (bit < 0) continue;
    std::vector<std::uint32_t> members;
    for (std::size_t i = 0; i < P.n; ++i) {
      if (P.active[i] && P.in_group(i, bit)) members.push_back(static_cast<std::uint32_t>(i));
    }
    if (members.empty()) continue;
    const double share = boundary_length(scene, region) * scene.discretisation.thickness /
                         static_cast<double>(members.size());
    for (const std::uint32_t i : members) {
      const std::array<double, 2> n = region_normal(scene, region, hole, P.X[i], P.Y[i]);
      nx[i] += n[0] * share;
      ny[i] += n[1] * share;
      on_surface[i] = 1;
    }
  }
}

/// The rows within two intact links of a marked row.
std::vector<std::uint8_t> within_two_links(const Links& L, std::vector<std::uint8_t> near) {
  for (int hop = 0; hop < 2; ++hop) {
    std::vector<std::uint8_t> next(near);
    for (std::size_t i = 0; i + 1 < L.offsets.size(); ++i) {
      for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1] && !next[i]; ++k) {
        next[i] = L.intact[k] && near[L.neighbour[k]];
      }
    }
    near.swap(next);
  }
  return near;
}

}  // namespace

SurfaceCorrection::SurfaceCorrection(const Scene& scene, std::size_t particles) {
  const SurfaceTreatment kind = scene.mechanics.surface;
  if (kind == SurfaceTreatment::none) return;
  if (const char* why = refusal(scene)) {
    const SourceRef& w = scene.mechanics.where;
    const char* name = kSurfaceTreatmentNames[static_cast<std::size_t>(kind)];
    throw SceneError(w.file.empty() ? scene.source_path : w.file, w.line, "mechanics.surface",
                     std::string("surface = \"") + name + "\": " + why,
                     "surface = \"none\" with [physics] fracture, with seepage coupled both "
                     "ways to the mechanics ([coupling] strain_storage and biot_stress), or "
                     "with gradient_correction = false");
  }
  on_ = true;
  consistency_ = kind == SurfaceTreatment::consistent;
  quad_on_.assign(particles, 0);
  surface_rows_.assign(particles, 0);
  for (auto& v : a_) v.assign(particles, 0.0);
  for (auto& v : c_) v.assign(particles, 0.0);
  for (auto& v : r_) v.assign(particles, 0.0);
}

void SurfaceCorrection::correct(const Scene& scene, const SimState& state,
                                std::span<const double> area, std::span<const std::uint32_t> rows) {
  const Particles& P = state.particles;
  const Links& L = state.links;
  const QuadraticCorrectionInput in{cspan(L.offsets), cspan(L.neighbour), cspan(P.X), cspan(P.Y),
                                    area,             cspan(L.dWx),       cspan(L.dWy),
                                    cspan(L.Bxx),     cspan(L.Bxy),       cspan(L.Byx),
                                    cspan(L.Byy),     cspan(L.intact),    scene.discretisation.spacing};
  const QuadraticCorrectionOutput out{mspan(quad_on_), mspan(a_[0]), mspan(a_[1]), mspan(a_[2]),
                                      mspan(a_[3]),    mspan(c_[0]), mspan(c_[1]), mspan(c_[2]),
                                      mspan(c_[3]),    mspan(c_[4]), mspan(c_[5])};
  if (rows.empty()) {
    for_rows(P.n, [&](std::size_t b, std::size_t e) { quadratic_correction(in, out, b, e); });
  } else {
    for (const std::uint32_t i : rows) quadratic_correction(in, out, i, i + 1);
  }
  // R = P C is 0 wherever the correction is off (surface_piola writes only rows with it).
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!quad_on_[i]) {
      for (auto& r : r_) r[i] = 0;
    }
  }
  // A surface row is one with the correction or with a neighbour that has it (any link:
  // the surface path is exact for every row, only slower).
  for (std::size_t i = 0; i < P.n; ++i) {
    std::uint8_t s = quad_on_[i];
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1] && !s; ++k) s = quad_on_[L.neighbour[k]];
    surface_rows_[i] = s;
  }
}

QuadraticView SurfaceCorrection::view(const Particles& P, double spacing) const {
  if (!on_) return {};
  return QuadraticView{cspan(quad_on_), cspan(P.X),    cspan(P.Y),    cspan(a_[0]),
                       cspan(a_[1]),    cspan(a_[2]),  cspan(a_[3]),  cspan(c_[0]),
                       cspan(c_[1]),    cspan(c_[2]),  cspan(c_[3]),  cspan(c_[4]),
                       cspan(c_[5]),    1.0 / spacing};
}

SurfacePiola SurfaceCorrection::piola(std::span<double> Qxx, std::span<double> Qxy,
                                      std::span<double> Qyx, std::span<double> Qyy) {
  return SurfacePiola{Qxx,          Qxy,          Qyx,          Qyy,          mspan(r_[0]),
                      mspan(r_[1]), mspan(r_[2]), mspan(r_[3]), mspan(r_[4]), mspan(r_[5])};
}

void SurfaceCorrection::build_consistency(const Scene& scene, const SimState& state,
                                          std::span<const std::string> opened,
                                          const SurfaceMaterial& m) {
  if (!consistency_) return;  // surface = "quadratic": no consistency force
  const Particles& P = state.particles;
  const Links& L = state.links;
  std::vector<double> nx, ny;
  std::vector<std::uint8_t> on_surface;
  surface_shares(scene, state, opened, nx, ny, on_surface);
  // e_i = V_i sum_k f_k A_j (g_ij - g_ji) is the momentum kernel's force of the uniform
  // stress P = I (the same link gradients, quadratic rows included).
  const std::size_t n = P.n;
  const std::vector<double> one(n, 1.0), zero(n, 0.0);
  std::vector<double> Ixx(L.Bxx), Ixy(L.Bxy), Iyx(L.Byx), Iyy(L.Byy);  // Q = I B
  std::vector<double> R0(n, 0.0), R1(n, 0.0), R2(n, 0.0), R3(n, 0.0), R4(n, 0.0), R5(n, 0.0);
  const QuadraticView quad = view(P, scene.discretisation.spacing);
  const SurfacePiola sp{mspan(Ixx), mspan(Ixy), mspan(Iyx), mspan(Iyy), mspan(R0),
                        mspan(R1),  mspan(R2),  mspan(R3),  mspan(R4),  mspan(R5)};
  surface_piola(cspan(one), cspan(zero), cspan(zero), cspan(one), quad, sp, 0, n);
  const MomentumInput in{link_view(L), cspan(P.X), cspan(P.Y), cspan(P.ux), cspan(P.uy),
                         cspan(P.vx), cspan(P.vy), cspan(one), cspan(zero), cspan(zero),
                         cspan(one), cspan(one), cspan(zero), cspan(zero), cspan(one),
                         cspan(P.volume), m.area, cspan(P.mass), cspan(P.material),
                         m.constants,
                         cspan(L.Bxx), cspan(L.Bxy), cspan(L.Byx), cspan(L.Byy),
                         cspan(Ixx), cspan(Ixy), cspan(Iyx), cspan(Iyy), m.density,
                         quad, cspan(surface_rows_),
                         cspan(R0), cspan(R1), cspan(R2), cspan(R3), cspan(R4), cspan(R5)};
  std::vector<double> ex(n, 0.0), ey(n, 0.0);
  for_rows(n, [&](std::size_t b, std::size_t e) {
    momentum(in, MomentumOptions{0, 0, m.h, 0}, mspan(ex), mspan(ey), b, e);
  });
  // c_i = e_i + n_i l_i t over the rows within two links of a surface particle (e_i is not 0
  // where a neighbour's neighbourhood is truncated); not near flaws or cracks elsewhere.
  const std::vector<std::uint8_t> near = within_two_links(L, std::move(on_surface));
  cons_rows_.clear();
  cons_cx_.clear();
  cons_cy_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (!P.active[i] || !near[i]) continue;
    const double cx = ex[i] + nx[i], cy = ey[i] + ny[i];
    if (cx == 0 && cy == 0) continue;
    cons_rows_.push_back(static_cast<std::uint32_t>(i));
    cons_cx_.push_back(cx);
    cons_cy_.push_back(cy);
  }
}

void SurfaceCorrection::add_consistency_force(const Particles& P, const Links& L,
                                              std::span<double> fx, std::span<double> fy) const {
  if (!on_ || cons_rows_.empty()) return;
  const ConsistencyInput ci{link_view(L),    cspan(P.volume), cspan(P.Pxx),    cspan(P.Pxy),
                            cspan(P.Pyx),    cspan(P.Pyy),    cspan(cons_rows_), cspan(cons_cx_),
                            cspan(cons_cy_)};
  for_rows(cons_rows_.size(), [&](std::size_t b, std::size_t e) {
    consistency_force(ci, fx, fy, b, e);
  });
}

void SurfaceCorrection::save(StateRecord& out) const {
  for (int k = 0; k < 4; ++k) out.put(kA[k], a_[k]);
  for (int k = 0; k < 6; ++k) out.put(kC[k], c_[k]);
  for (int k = 0; k < 6; ++k) out.put(kR[k], r_[k]);
  out.put("cons_cx", cons_cx_);
  out.put("cons_cy", cons_cy_);
  out.put("quad_on", quad_on_);
  out.put("surface_rows", surface_rows_);
  out.put("cons_rows", cons_rows_);
}

void SurfaceCorrection::load(const StateRecord& in) {
  // sized by the constructor: the sizes must agree
  for (int k = 0; k < 4; ++k) in.get_into(kA[k], a_[k]);
  for (int k = 0; k < 6; ++k) in.get_into(kC[k], c_[k]);
  for (int k = 0; k < 6; ++k) in.get_into(kR[k], r_[k]);
  cons_cx_ = in.get<double>("cons_cx");
  cons_cy_ = in.get<double>("cons_cy");
  in.get_into("quad_on", quad_on_);
  in.get_into("surface_rows", surface_rows_);
  cons_rows_ = in.get<std::uint32_t>("cons_rows");
}

}  // namespace htmsph
