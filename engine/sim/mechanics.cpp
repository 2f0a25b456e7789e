#include "engine/sim/mechanics.hpp"

#include <algorithm>
#include <atomic>
#include <climits>
#include <cstdint>
#include <cmath>
#include <numbers>
#include <sstream>

#include "engine/geometry/domain.hpp"
#include "engine/io/checkpoint_file.hpp"
#include "engine/scene/load.hpp"
#include "engine/sim/boundary.hpp"
#include "engine/sim/parallel.hpp"
#include "engine/sim/run_error.hpp"
#include "engine/sim/spans.hpp"
#include "kernels/contact.hpp"
#include "kernels/deformation_gradient.hpp"
#include "kernels/integrate.hpp"
#include "kernels/momentum.hpp"

namespace htmsph {

namespace {

/// The outward normal of the rock at a hole-wall point p (pointing into the hole): minus
/// the gradient of the distance to the outline, by central differences.
std::array<double, 2> wall_normal(const Hole& h, const Vec2& p, double dx) {
  const double e = 1e-4 * dx;
  const double gx = distance_to_hole(h, {p[0] + e, p[1]}) - distance_to_hole(h, {p[0] - e, p[1]});
  const double gy = distance_to_hole(h, {p[0], p[1] + e}) - distance_to_hole(h, {p[0], p[1] - e});
  const double n = std::hypot(gx, gy);
  if (!(n > 0)) return {0, 0};
  return {-gx / n, -gy / n};
}

std::string where_of(const Scene& scene, const SourceRef& w) {
  return w.file.empty() ? scene.source_path : w.file;
}

}  // namespace

MechanicsModel::MechanicsModel(const Scene& scene, SimState& state) : scene_(scene), state_(state) {
  Particles& P = state_.particles;
  for (const Material& m : scene.materials) {
    constants_.push_back(ElasticConstants::from(
        m[Prop::youngs_modulus].value_or(0), m[Prop::poisson_ratio].value_or(0),
        m[Prop::density].value_or(0), m[Prop::biot_coefficient].value_or(1.0),
        m[Prop::thermal_expansion].value_or(0.0)));
  }
  for (const Material& m : scene.materials) {
    tan_phi_.push_back(std::tan(m[Prop::friction_angle].value_or(0.0)));
  }
  if (scene.physics.fracture && scene.fracture.contact && scene.fracture.contact_shear_stiffness > 0) {
    slip_.assign(2 * state_.links.size(), 0.0);
  }
  area_.resize(P.n);
  density_.resize(P.n);
  for (std::size_t i = 0; i < P.n; ++i) {
    area_[i] = P.volume[i] / scene.discretisation.thickness;
    density_[i] = P.mass[i] / P.volume[i];
  }
  for (auto* q : {&qxx_, &qxy_, &qyx_, &qyy_}) q->assign(P.n, 0.0);
  strain_ = scene.mechanics.strain == StrainMeasure::green_lagrange ? StrainKind::green_lagrange
                                                                    : StrainKind::euler_almansi;
  h_ = 0.5 * scene.discretisation.support_radius;
  {
    // The coupling stress the energy balance follows (account_coupling), from the state's
    // pore pressure and temperature as they start.
    bool coupled = false;
    for (const ElasticConstants& c : constants_) {
      coupled = coupled || (c.biot != 0 && P.p.size() == P.n) || (c.thermal != 0 && P.T.size() == P.n);
    }
    if (coupled) {
      const bool has_p = P.p.size() == P.n, has_T = P.T.size() == P.n;
      b_used_.resize(P.n);
      trE_used_.assign(P.n, 0.0);  // F = I
      for (std::size_t i = 0; i < P.n; ++i) {
        const ElasticConstants& c = constants_[P.material[i]];
        b_used_[i] = (has_p ? c.biot * (P.p[i] - scene.initial.pore_pressure) : 0.0) +
                     (has_T ? c.thermal * (P.T[i] - scene.initial.temperature) : 0.0);
      }
    }
  }

  // Prestress: a given tensor, or vertical stress with K0 (plus the overburden below the
  // top when gravity points down); sigma_zz = K0 sigma_v, or nu (sxx + syy) for a tensor.
  const Initial& ini = scene.initial;
  const double top = scene.domain.origin[1] + scene.domain.height;
  const double g_down = std::max(0.0, -scene.physics.gravity[1]);
  for (std::size_t i = 0; i < P.n; ++i) {
    double sx = 0, sy = 0, sxy = 0, sz = 0;
    if (ini.stress) {
      const Material& m = scene.materials[P.material[i]];
      sx = (*ini.stress)[0];
      sy = (*ini.stress)[1];
      sxy = (*ini.stress)[2];
      sz = m[Prop::poisson_ratio].value_or(0) * (sx + sy);
    } else if (ini.vertical_stress) {
      const double rho = constants_[P.material[i]].density;
      const double sv = *ini.vertical_stress + rho * g_down * (top - P.Y[i]);
      sy = -sv;
      sx = -ini.lateral_coefficient * sv;
      sz = sx;
    }
    P.s0xx[i] = P.sxx[i] = P.Pxx[i] = sx;
    P.s0yy[i] = P.syy[i] = P.Pyy[i] = sy;
    P.s0xy[i] = P.sxy[i] = P.Pxy[i] = P.Pyx[i] = sxy;
    P.s0zz[i] = P.szz[i] = sz;
  }
  // Holes excavated by a stage are still rock now; holes open from the start have no
  // particles. Validate every stage's conditions up front, so that a bad one fails at load.
  for (std::size_t s = 0; s < scene.stages.size(); ++s) set_stage_conditions(s);
  balance_pending_ = ini.balance && (ini.vertical_stress || ini.stress);
  if (scene.mechanics.surface == SurfaceTreatment::consistent) {
    // The surface terms are built once from the reference links (and again at each
    // excavation); links that break during a run would leave them stale.
    // With the seepage's two-way Biot coupling (the strain rate in the pore-pressure
    // equation and the pore pressure in the stress) the Terzaghi column of
    // tests/test_coupling.cpp diverged within 200 to 1300 steps for hourglass 0, 1 and 10,
    // while the same column without seepage is stable: its stable step is lower, by an
    // amount that depends on the seepage step (docs/MECHANICS.md), and the engine's limit
    // does not know it yet: refused until it does.
    const bool biot_two_way = scene.physics.seepage && scene.coupling.strain_storage &&
                              scene.coupling.biot_stress;
    const char* why = !scene.discretisation.gradient_correction
                          ? "it builds on the gradient correction, which is off"
                      : scene.physics.fracture
                          ? "links that break in a run would leave its surface terms stale"
                      : biot_two_way
                          ? "with the two-way Biot coupling of seepage its stable step is "
                            "lower than the engine's limit (the Terzaghi column diverges at "
                            "cfl 0.42 with 5e-5 s seepage steps)"
                          : nullptr;
    if (why) {
      throw SceneError(where_of(scene, scene.mechanics.where), scene.mechanics.where.line,
                       "mechanics.surface", std::string("surface = \"consistent\": ") + why,
                       "surface = \"none\" with [physics] fracture, with seepage coupled both "
                       "ways to the mechanics ([coupling] strain_storage and biot_stress), or "
                       "with gradient_correction = false");
    }
    quadratic_ = consistent_ = true;
  }
  if (quadratic_) {
    quad_on_.assign(P.n, 0);
    surface_rows_.assign(P.n, 0);
    for (auto* v : {&qaxx_, &qaxy_, &qayx_, &qayy_, &qcx0_, &qcx1_, &qcx2_, &qcy0_, &qcy1_,
                    &qcy2_, &rx0_, &rx1_, &rx2_, &ry0_, &ry1_, &ry2_}) {
      v->assign(P.n, 0.0);
    }
    correct_surface({});
    if (consistent_) surface_consistency();
  }
  constraints_.clear();
  load_particle_.clear();
  load_x_.clear();
  load_y_.clear();
}

bool MechanicsModel::runs_in(std::size_t s) const {
  return scene_.stages[s].kind != StageKind::steady_flow;
}

void MechanicsModel::set_stage_conditions(std::size_t s, bool opened_walls_only) {
  const Stage& stage = scene_.stages[s];
  const Particles& P = state_.particles;
  const double dx = scene_.discretisation.spacing;
  const double t = scene_.discretisation.thickness;
  constraints_.clear();
  load_particle_.clear();
  load_x_.clear();
  load_y_.clear();
  std::vector<double> lx(P.n, 0.0), ly(P.n, 0.0);
  std::vector<std::uint8_t> loaded(P.n, 0);

  for (const Boundary& b : scene_.boundaries) {
    if (!applies_in(b, stage.name)) continue;
    const bool normal = b.field == BcField::normal_displacement || b.field == BcField::normal_pressure;
    const bool load = b.field == BcField::normal_pressure || b.field == BcField::traction_x ||
                      b.field == BcField::traction_y;
    const bool kinematic = b.field == BcField::displacement_x || b.field == BcField::displacement_y ||
                           b.field == BcField::velocity_x || b.field == BcField::velocity_y ||
                           b.field == BcField::normal_displacement;
    if (!load && !kinematic) continue;  // a seepage or heat condition
    const int bit = state_.groups.bit(b.region);
    if (opened_walls_only && load && b.region.rfind("wall:", 0) == 0) {
      const std::string name = b.region.substr(5);
      bool open = std::find(opened_.begin(), opened_.end(), name) != opened_.end();
      for (const Hole& h : scene_.domain.holes) open = open || (h.name == name && h.excavate_at.empty());
      if (!open) continue;
    }
    // The region's normal and length: an outer side or a hole wall.
    const Hole* hole = nullptr;
    std::array<double, 2> side{0, 0};
    if (b.region == "left") side = {-1, 0};
    else if (b.region == "right") side = {1, 0};
    else if (b.region == "bottom") side = {0, -1};
    else if (b.region == "top") side = {0, 1};
    // a quarter-arc of a disc: the normal is radial at each particle
    const bool radial =
        scene_.domain.shape == DomainShape::disc && (side[0] != 0 || side[1] != 0);
    for (const Hole& h : scene_.domain.holes) {
      if ("wall:" + h.name == b.region) hole = &h;
    }
    const double length = boundary_length(scene_, b.region);
    if ((normal || load) && length == 0) {
      throw SceneError(where_of(scene_, b.where), b.where.line, "boundary.field",
                       std::string(normal ? "a normal" : "a traction") + " condition on region '" +
                           b.region + "', which has no outward normal or length",
                       "displacement_x, displacement_y, velocity_x or velocity_y on this region; "
                       "normal and traction conditions on left, right, bottom, top or wall:HOLE");
    }
    std::vector<std::uint32_t> members;
    for (std::size_t i = 0; i < P.n; ++i) {
      if (P.in_group(i, bit)) members.push_back(static_cast<std::uint32_t>(i));
    }
    if (members.empty()) continue;
    const double tributary = length * t / static_cast<double>(members.size());  // m^2 each
    for (const std::uint32_t i : members) {
      std::array<double, 2> n = side;
      if (hole) n = wall_normal(*hole, {P.X[i], P.Y[i]}, dx);
      if (radial) {
        const Vec2 c = disc_centre(scene_.domain);
        const double rx = P.X[i] - c[0], ry = P.Y[i] - c[1], r = std::hypot(rx, ry);
        n = r > 0 ? std::array<double, 2>{rx / r, ry / r} : side;
      }
      switch (b.field) {
        case BcField::displacement_x: constraints_.push_back({i, 1, 0, b.value, false}); break;
        case BcField::displacement_y: constraints_.push_back({i, 0, 1, b.value, false}); break;
        case BcField::velocity_x: constraints_.push_back({i, 1, 0, b.value, true}); break;
        case BcField::velocity_y: constraints_.push_back({i, 0, 1, b.value, true}); break;
        case BcField::normal_displacement:
          constraints_.push_back({i, n[0], n[1], b.value, false});
          break;
        case BcField::normal_pressure:
          lx[i] -= b.value * n[0] * tributary;
          ly[i] -= b.value * n[1] * tributary;
          loaded[i] = 1;
          break;
        case BcField::traction_x: lx[i] += b.value * tributary; loaded[i] = 1; break;
        case BcField::traction_y: ly[i] += b.value * tributary; loaded[i] = 1; break;
        default: break;
      }
    }
  }
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!loaded[i]) continue;
    load_particle_.push_back(static_cast<std::uint32_t>(i));
    load_x_.push_back(lx[i]);
    load_y_.push_back(ly[i]);
  }
}

void MechanicsModel::excavate(const std::string& hole) {
  Particles& P = state_.particles;
  opened_.push_back(hole);
  Links& L = state_.links;
  const int bit = state_.groups.bit("hole:" + hole);
  std::vector<std::uint8_t> touched(P.n, 0);
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!P.in_group(i, bit) || P.active[i] == 0) continue;
    P.active[i] = 0;
    P.vx[i] = P.vy[i] = P.fx[i] = P.fy[i] = 0;
    const auto step = static_cast<std::int32_t>(std::min<std::int64_t>(state_.step, INT32_MAX));
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
      touched[L.neighbour[k]] = 1;
      if (L.intact[k] == 0) continue;  // broken before (a crack): keeps its mode
      for (const std::uint32_t e : {k, L.twin[k]}) {
        L.intact[e] = 0;
        L.mode[e] = static_cast<std::uint8_t>(LinkFailureMode::excavated);
        L.broken_step[e] = step;
      }
    }
  }
  std::vector<std::uint32_t> rows;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (touched[i] && P.active[i]) rows.push_back(static_cast<std::uint32_t>(i));
  }
  const LinkOptions opt = link_options(scene_.discretisation);
  recorrect_rows(L, cspan(P.X), cspan(P.Y), cspan(area_), opt, rows);
  if (quadratic_) correct_surface(rows);
  if (consistent_) surface_consistency();
}

void MechanicsModel::surface_consistency() {
  const Particles& P = state_.particles;
  const Links& L = state_.links;
  const double t = scene_.discretisation.thickness;
  const double dx = scene_.discretisation.spacing;
  // n_i l_i t of the particles of the open surfaces: the outer sides and the walls of the
  // holes open now, their length shared equally among their particles (as the loads are).
  std::vector<double> nx(P.n, 0.0), ny(P.n, 0.0);
  std::vector<std::uint8_t> on_surface(P.n, 0);
  std::vector<std::pair<std::string, const Hole*>> surfaces{
      {"left", nullptr}, {"right", nullptr}, {"bottom", nullptr}, {"top", nullptr}};
  for (const Hole& h : scene_.domain.holes) {
    const bool open = h.excavate_at.empty() ||
                      std::find(opened_.begin(), opened_.end(), h.name) != opened_.end();
    if (open) surfaces.emplace_back("wall:" + h.name, &h);
  }
  for (const auto& [region, hole] : surfaces) {
    const int bit = state_.groups.bit(region);
    if (bit < 0) continue;
    std::vector<std::uint32_t> members;
    for (std::size_t i = 0; i < P.n; ++i) {
      if (P.active[i] && P.in_group(i, bit)) members.push_back(static_cast<std::uint32_t>(i));
    }
    if (members.empty()) continue;
    const double share = boundary_length(scene_, region) * t / static_cast<double>(members.size());
    std::array<double, 2> side{0, 0};
    if (region == "left") side = {-1, 0};
    else if (region == "right") side = {1, 0};
    else if (region == "bottom") side = {0, -1};
    else if (region == "top") side = {0, 1};
    const bool radial = scene_.domain.shape == DomainShape::disc && hole == nullptr;
    for (const std::uint32_t i : members) {
      std::array<double, 2> n = side;
      if (hole) n = wall_normal(*hole, {P.X[i], P.Y[i]}, dx);
      if (radial) {
        const Vec2 c = disc_centre(scene_.domain);
        const double rx = P.X[i] - c[0], ry = P.Y[i] - c[1], r = std::hypot(rx, ry);
        if (r > 0) n = {rx / r, ry / r};
      }
      nx[i] += n[0] * share;
      ny[i] += n[1] * share;
      on_surface[i] = 1;
    }
  }
  // e_i = V_i sum_k f_k A_j (g_ij - g_ji) is the momentum kernel's force of the uniform
  // stress P = I (the same link gradients, quadratic rows included).
  const std::size_t n = P.n;
  const std::vector<double> one(n, 1.0), zero(n, 0.0);
  std::vector<double> Ixx(L.Bxx), Ixy(L.Bxy), Iyx(L.Byx), Iyy(L.Byy);  // Q = I B
  std::vector<double> R0(n, 0.0), R1(n, 0.0), R2(n, 0.0), R3(n, 0.0), R4(n, 0.0), R5(n, 0.0);
  const QuadraticView quad = quadratic_view();
  const SurfacePiola sp{mspan(Ixx), mspan(Ixy), mspan(Iyx), mspan(Iyy), mspan(R0),
                        mspan(R1),  mspan(R2),  mspan(R3),  mspan(R4),  mspan(R5)};
  surface_piola(cspan(one), cspan(zero), cspan(zero), cspan(one), quad, sp, 0, n);
  const MomentumInput in{link_view(L), cspan(P.X), cspan(P.Y), cspan(P.ux), cspan(P.uy),
                         cspan(P.vx), cspan(P.vy), cspan(one), cspan(zero), cspan(zero),
                         cspan(one), cspan(one), cspan(zero), cspan(zero), cspan(one),
                         cspan(P.volume), cspan(area_), cspan(P.mass), cspan(P.material),
                         cspan(constants_),
                         cspan(L.Bxx), cspan(L.Bxy), cspan(L.Byx), cspan(L.Byy),
                         cspan(Ixx), cspan(Ixy), cspan(Iyx), cspan(Iyy), cspan(density_),
                         quad, cspan(surface_rows_),
                         cspan(R0), cspan(R1), cspan(R2), cspan(R3), cspan(R4), cspan(R5)};
  std::vector<double> ex(n, 0.0), ey(n, 0.0);
  for_rows(n, [&](std::size_t b, std::size_t e) {
    momentum(in, MomentumOptions{0, 0, h_, 0}, mspan(ex), mspan(ey), b, e);
  });
  // c_i = e_i + n_i l_i t over the rows within two links of a surface particle (e_i is not 0
  // where a neighbour's neighbourhood is truncated); not near flaws or cracks elsewhere.
  std::vector<std::uint8_t> near(on_surface);
  for (int hop = 0; hop < 2; ++hop) {
    std::vector<std::uint8_t> next(near);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1] && !next[i]; ++k) {
        next[i] = L.intact[k] && near[L.neighbour[k]];
      }
    }
    near.swap(next);
  }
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

void MechanicsModel::correct_surface(std::span<const std::uint32_t> rows) {
  const Particles& P = state_.particles;
  const Links& L = state_.links;
  const QuadraticCorrectionInput in{cspan(L.offsets), cspan(L.neighbour), cspan(P.X), cspan(P.Y),
                                    cspan(area_),     cspan(L.dWx),       cspan(L.dWy),
                                    cspan(L.Bxx),     cspan(L.Bxy),       cspan(L.Byx),
                                    cspan(L.Byy),     cspan(L.intact),    scene_.discretisation.spacing};
  const QuadraticCorrectionOutput out{mspan(quad_on_), mspan(qaxx_), mspan(qaxy_), mspan(qayx_),
                                      mspan(qayy_),    mspan(qcx0_), mspan(qcx1_), mspan(qcx2_),
                                      mspan(qcy0_),    mspan(qcy1_), mspan(qcy2_)};
  if (rows.empty()) {
    for_rows(P.n, [&](std::size_t b, std::size_t e) { quadratic_correction(in, out, b, e); });
  } else {
    for (const std::uint32_t i : rows) quadratic_correction(in, out, i, i + 1);
  }
  // R = P C is 0 wherever the correction is off (surface_piola writes only rows with it).
  for (std::size_t i = 0; i < P.n; ++i) {
    if (!quad_on_[i]) rx0_[i] = rx1_[i] = rx2_[i] = ry0_[i] = ry1_[i] = ry2_[i] = 0;
  }
  // A surface row is one with the correction or with a neighbour that has it (any link:
  // the surface path is exact for every row, only slower).
  for (std::size_t i = 0; i < P.n; ++i) {
    std::uint8_t s = quad_on_[i];
    for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1] && !s; ++k) s = quad_on_[L.neighbour[k]];
    surface_rows_[i] = s;
  }
}

QuadraticView MechanicsModel::quadratic_view() const {
  if (!quadratic_) return {};
  const Particles& P = state_.particles;
  return QuadraticView{cspan(quad_on_), cspan(P.X),    cspan(P.Y),    cspan(qaxx_),
                       cspan(qaxy_),    cspan(qayx_),  cspan(qayy_),  cspan(qcx0_),
                       cspan(qcx1_),    cspan(qcx2_),  cspan(qcy0_),  cspan(qcy1_),
                       cspan(qcy2_),    1.0 / scene_.discretisation.spacing};
}

void MechanicsModel::begin_stage(std::size_t s) {
  stage_ = s;
  stats_ = MechanicsStats{};
  previous_kinetic_ = 0;
  rising_ = false;
  if (balance_pending_ && runs_in(s)) {  // before this stage's excavation
    compute_balance(s);
    balance_pending_ = false;
  }
  const Stage& stage = scene_.stages[s];
  relief_x_.clear();
  relief_y_.clear();
  relief_steps_ = 0;
  if (!stage.excavate.empty() && stage.relief_steps > 0 && runs_in(s)) {
    // Stress relief: the force the removed rock exerted on the rest is kept as a load and
    // relaxed linearly over relief_steps, so that the excavation is quasi-static.
    Particles& P = state_.particles;
    set_stage_conditions(s, /*opened_walls_only=*/true);
    apply_displacement_constraints(0.0);
    deformation();
    stress(state_.step);
    undamped_forces(0.0);
    std::vector<double> bx(P.fx), by(P.fy);
    for (const std::string& h : stage.excavate) excavate(h);
    deformation();
    stress(state_.step);
    undamped_forces(0.0);
    relief_x_.resize(P.n);
    relief_y_.resize(P.n);
    for (std::size_t i = 0; i < P.n; ++i) {
      relief_x_[i] = P.active[i] ? bx[i] - P.fx[i] : 0.0;
      relief_y_[i] = P.active[i] ? by[i] - P.fy[i] : 0.0;
    }
    relief_steps_ = stage.relief_steps;
  } else {
    for (const std::string& h : stage.excavate) excavate(h);
  }
  set_stage_conditions(s);
  free_.assign(state_.particles.active.begin(), state_.particles.active.end());
  if (!runs_in(s)) return;
  apply_displacement_constraints(0.0);
  deformation();
  stress(state_.step);
  forces(0.0);
}

void MechanicsModel::compute_balance(std::size_t s) {
  Particles& P = state_.particles;
  set_stage_conditions(s, /*opened_walls_only=*/true);
  free_.assign(P.active.begin(), P.active.end());
  balance_x_.clear();
  balance_y_.clear();
  apply_displacement_constraints(0.0);
  deformation();
  stress(state_.step);
  undamped_forces(0.0);
  balance_x_.resize(P.n);
  balance_y_.resize(P.n);
  for (std::size_t i = 0; i < P.n; ++i) {
    balance_x_[i] = P.active[i] ? -P.fx[i] : 0.0;
    balance_y_[i] = P.active[i] ? -P.fy[i] : 0.0;
  }
  balance_D_.assign(P.D.begin(), P.D.end());
}

void MechanicsModel::end_stage(std::size_t s) {
  if (!scene_.stages[s].zero_displacement) return;
  balance_pending_ = scene_.initial.balance;
  Particles& P = state_.particles;
  for (std::size_t i = 0; i < P.n; ++i) {
    // sigma = s0 + C:e - [alpha (p - p0) + 3 K beta (T - T0)] I: keep the coupling part out
    // of the new prestress so that it is not counted twice later.
    const ElasticConstants& c = constants_[P.material[i]];
    double coupling = 0;
    if (!P.p.empty()) coupling += c.biot * (P.p[i] - scene_.initial.pore_pressure);
    if (!P.T.empty()) coupling += c.thermal * (P.T[i] - scene_.initial.temperature);
    P.s0xx[i] = P.sxx[i] + coupling;
    P.s0yy[i] = P.syy[i] + coupling;
    P.s0xy[i] = P.sxy[i];
    P.s0zz[i] = P.szz[i] + coupling;
    P.ux[i] = P.uy[i] = P.vx[i] = P.vy[i] = 0;
    P.Fxx[i] = P.Fyy[i] = 1;
    P.Fxy[i] = P.Fyx[i] = 0;
  }
}

bool MechanicsModel::converged() const {
  const StopRule& rule = scene_.stages[stage_].stop;
  if (!rule.residual && !rule.kinetic_energy) return false;
  if (stats_.steps < 2 || stats_.steps < relief_steps_) return false;
  bool ok = true;
  if (rule.residual) ok = ok && stats_.residual < *rule.residual;
  if (rule.kinetic_energy) {
    const bool kinetic = scene_.stages[stage_].kinetic_damping;
    const double e = kinetic ? stats_.last_peak : stats_.kinetic_energy;
    ok = ok && stats_.peak_kinetic > 0 && (!kinetic || stats_.peaks >= 2) &&
         e < *rule.kinetic_energy * stats_.peak_kinetic;
  }
  return ok;
}

void MechanicsModel::apply_velocity_constraints() {
  Particles& P = state_.particles;
  for (const Constraint& c : constraints_) {
    const std::uint32_t i = c.particle;
    const double target = c.velocity ? c.value : 0.0;
    const double d = target - (P.vx[i] * c.nx + P.vy[i] * c.ny);
    P.vx[i] += d * c.nx;
    P.vy[i] += d * c.ny;
  }
}

void MechanicsModel::apply_displacement_constraints(double /*dt*/) {
  Particles& P = state_.particles;
  for (const Constraint& c : constraints_) {
    if (c.velocity) continue;  // u advances with the prescribed velocity
    const std::uint32_t i = c.particle;
    const double d = c.value - (P.ux[i] * c.nx + P.uy[i] * c.ny);
    P.ux[i] += d * c.nx;
    P.uy[i] += d * c.ny;
  }
}

void MechanicsModel::kick_drift(double dt) {
  Particles& P = state_.particles;
  const KickInput kin{cspan(P.fx), cspan(P.fy), cspan(P.mass), cspan(P.active)};
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    htmsph::kick(kin, 0.5 * dt, mspan(P.vx), mspan(P.vy), b, e);
  });
  apply_velocity_constraints();
  stats_.work += dt * external_power();
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    drift(cspan(P.vx), cspan(P.vy), dt, cspan(P.active), mspan(P.ux), mspan(P.uy), b, e);
  });
  apply_displacement_constraints(dt);
}

double MechanicsModel::external_power() const {
  // The drift moves every particle by v dt with the forces of the latest force evaluation
  // (f_n): the constant loads (gravity, pressure and traction loads, the balance) do exactly
  // f . du over it, the relief its weight at f_n times du. A prescribed velocity's reaction
  // is what cancels the rest of the force along the constraint: -(f_n . n) (v . n).
  const Particles& P = state_.particles;
  const double gx = scene_.physics.gravity[0], gy = scene_.physics.gravity[1];
  const bool balance = !balance_x_.empty(), relief = !relief_x_.empty() && relief_w_ != 0;
  double power = sum_rows<double>(P.n, [&](std::size_t b, std::size_t e) {
    double s = 0;
    for (std::size_t i = b; i < e; ++i) {
      if (!P.active[i]) continue;
      double fx = P.mass[i] * gx, fy = P.mass[i] * gy;
      if (balance) fx += balance_x_[i], fy += balance_y_[i];
      if (relief) fx += relief_w_ * relief_x_[i], fy += relief_w_ * relief_y_[i];
      s += fx * P.vx[i] + fy * P.vy[i];
    }
    return s;
  });
  for (std::size_t k = 0; k < load_particle_.size(); ++k) {
    const std::uint32_t i = load_particle_[k];
    power += load_x_[k] * P.vx[i] + load_y_[k] * P.vy[i];
  }
  for (const Constraint& c : constraints_) {
    if (!c.velocity) continue;  // a held component does not move
    const std::uint32_t i = c.particle;
    power -= (P.fx[i] * c.nx + P.fy[i] * c.ny) * (P.vx[i] * c.nx + P.vy[i] * c.ny);
  }
  return power;
}

void MechanicsModel::deformation() {
  Particles& P = state_.particles;
  const Links& L = state_.links;
  VectorGradientInput in{link_view(L),      cspan(area_), cspan(P.ux),  cspan(P.uy),
                         quadratic_view(),  cspan(L.Bxx), cspan(L.Bxy), cspan(L.Byx),
                         cspan(L.Byy)};
  const TensorOutput out{mspan(P.Fxx), mspan(P.Fxy), mspan(P.Fyx), mspan(P.Fyy)};
  // every particle's record (area, u) first, then the link sums read them
  const std::span<double> records = aligned_records(gradient_packed_, 4 * P.n);
  for_rows(P.n, [&](std::size_t b, std::size_t e) { pack_vector_gradient(in, records, b, e); });
  in.packed = records;
  for_rows(P.n, [&](std::size_t b, std::size_t e) { vector_gradient(in, out, true, b, e); });
}

void MechanicsModel::stress(std::int64_t step) {
  Particles& P = state_.particles;
  const StressInput in{cspan(P.Fxx),  cspan(P.Fxy),  cspan(P.Fyx),  cspan(P.Fyy),
                       cspan(P.s0xx), cspan(P.s0yy), cspan(P.s0xy), cspan(P.s0zz),
                       cspan(P.material), cspan(constants_), cspan(P.p), cspan(P.T),
                       scene_.initial.pore_pressure, scene_.initial.temperature, cspan(P.active)};
  const StressOutput out{mspan(P.sxx), mspan(P.syy), mspan(P.sxy), mspan(P.szz),
                         mspan(P.Pxx), mspan(P.Pxy), mspan(P.Pyx), mspan(P.Pyy)};
  std::atomic<std::size_t> bad{StressStatus::none};
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    const StressStatus st = htmsph::stress(in, out, strain_, b, e);
    if (st.ok()) return;
    std::size_t cur = bad.load();
    while (st.particle < cur && !bad.compare_exchange_weak(cur, st.particle)) {
    }
  });
  const std::size_t i = bad.load();
  if (i == StressStatus::none) {
    if (!b_used_.empty()) account_coupling();
    return;
  }
  const double J = P.Fxx[i] * P.Fyy[i] - P.Fxy[i] * P.Fyx[i];
  std::ostringstream m;
  m << "step " << step << ": particle " << i << " at (" << P.X[i] << ", " << P.Y[i] << ") m: ";
  if (!std::isfinite(J)) {
    m << "deformation gradient is not finite (det F = " << J
      << "): the run diverged; likely a time step above the stable limit (lower the stage's "
         "cfl or dt)";
  } else if (J <= 0) {
    m << "inverted particle, det F = " << J
      << " <= 0: likely a time step above the stable limit (lower the stage's cfl), "
         "zero-energy modes ([mechanics] hourglass between 1 and 10 controls them), or a load "
         "beyond what the rock carries (contact off: closed cracks interpenetrate)";
  } else {
    m << "stress is not finite (sigma_xx = " << P.sxx[i] << ", det F = " << J
      << "): check the material constants, pore pressure and temperature of this particle";
  }
  throw RunError(m.str());
}

void MechanicsModel::account_coupling() {
  // The stored energy's coupling part is -b tr E (engine/sim/guards.hpp): a change of b at
  // fixed F changes it by -tr E db, which is work done on the rock by the pore water or the
  // heat (the energy balance of the stability guard).
  Particles& P = state_.particles;
  const bool has_p = P.p.size() == P.n, has_T = P.T.size() == P.n;
  const double p0 = scene_.initial.pore_pressure, T0 = scene_.initial.temperature;
  // The leapfrog's internal work over a step is the trapezoid of the forces of its two ends,
  // so the change of b between them acts at the mean of their tr E.
  stats_.coupling_work += sum_rows<double>(P.n, [&](std::size_t lo, std::size_t hi) {
    double w = 0;
    for (std::size_t i = lo; i < hi; ++i) {
      if (!P.active[i]) continue;
      const double trE = 0.5 * (P.Fxx[i] * P.Fxx[i] + P.Fyx[i] * P.Fyx[i] - 1) +
                         0.5 * (P.Fxy[i] * P.Fxy[i] + P.Fyy[i] * P.Fyy[i] - 1);
      const ElasticConstants& c = constants_[P.material[i]];
      const double b =
          (has_p ? c.biot * (P.p[i] - p0) : 0.0) + (has_T ? c.thermal * (P.T[i] - T0) : 0.0);
      const double db = b - b_used_[i];
      b_used_[i] = b;
      w -= P.volume[i] * 0.5 * (trE + trE_used_[i]) * db;
      trE_used_[i] = trE;
    }
    return w;
  });
}

void MechanicsModel::forces(double contact_dt) {
  undamped_forces(contact_dt);
  Particles& P = state_.particles;
  const Stage& stage = scene_.stages[stage_];
  if (stage.viscous_damping > 0 || stage.local_damping > 0) {
    const DampingOptions d{stage.viscous_damping, stage.local_damping};
    for_rows(P.n, [&](std::size_t b, std::size_t e) {
      damp(d, cspan(P.mass), cspan(P.vx), cspan(P.vy), mspan(P.fx), mspan(P.fy), b, e);
    });
  }
}

void MechanicsModel::undamped_forces(double contact_dt) {
  Particles& P = state_.particles;
  const Links& L = state_.links;
  const QuadraticView quad = quadratic_view();
  const SurfacePiola sp{mspan(qxx_), mspan(qxy_), mspan(qyx_), mspan(qyy_), mspan(rx0_),
                        mspan(rx1_), mspan(rx2_), mspan(ry0_), mspan(ry1_), mspan(ry2_)};
  // Q = P B (and P A, P C on the quadratic rows) of a row range, then, in the same pass, the
  // records of that range: a record reads only its own row's Q (one pass over the particles
  // instead of two, Q still in cache when packed)
  const auto piola = [&](std::size_t b, std::size_t e) {
    correct_piola(cspan(P.Pxx), cspan(P.Pxy), cspan(P.Pyx), cspan(P.Pyy), cspan(L.Bxx),
                  cspan(L.Bxy), cspan(L.Byx), cspan(L.Byy), mspan(qxx_), mspan(qxy_),
                  mspan(qyx_), mspan(qyy_), b, e);
    if (quadratic_) {
      surface_piola(cspan(P.Pxx), cspan(P.Pxy), cspan(P.Pyx), cspan(P.Pyy), quad, sp, b, e);
    }
  };
  MomentumInput in{link_view(L),
                   cspan(P.X), cspan(P.Y), cspan(P.ux), cspan(P.uy), cspan(P.vx), cspan(P.vy),
                   cspan(P.Fxx), cspan(P.Fxy), cspan(P.Fyx), cspan(P.Fyy),
                   cspan(P.Pxx), cspan(P.Pxy), cspan(P.Pyx), cspan(P.Pyy),
                   cspan(P.volume), cspan(area_), cspan(P.mass), cspan(P.material),
                   cspan(constants_),
                   cspan(L.Bxx), cspan(L.Bxy), cspan(L.Byx), cspan(L.Byy),
                   cspan(qxx_), cspan(qxy_), cspan(qyx_), cspan(qyy_), cspan(density_),
                   quad, cspan(surface_rows_),
                   cspan(rx0_), cspan(rx1_), cspan(rx2_), cspan(ry0_), cspan(ry1_), cspan(ry2_)};
  const MomentumOptions opt{scene_.mechanics.viscosity_alpha, scene_.mechanics.viscosity_beta, h_,
                            scene_.mechanics.hourglass};
  // every particle's record first (a neighbour's values in one or two cache lines), then the
  // link sums read them
  const bool hourglass = opt.hourglass > 0;
  const std::size_t stride = momentum_pack_stride(hourglass);
  const std::span<double> packed = aligned_records(packed_, P.n * stride);
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    piola(b, e);
    pack_momentum(in, hourglass, packed, b, e);
  });
  in.packed = packed;
  in.packed_stride = stride;
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    momentum(in, opt, mspan(P.fx), mspan(P.fy), b, e);
  });
  if (scene_.physics.fracture && scene_.fracture.contact) {
    // closed cracks: compression and friction, the tangential springs advanced by the step
    const ContactInput ci{link_view(L),        cspan(P.X),      cspan(P.Y),      cspan(P.ux),
                          cspan(P.uy),         cspan(P.vx),     cspan(P.vy),     cspan(P.volume),
                          cspan(area_),        cspan(P.mass),   cspan(P.material),
                          cspan(constants_),   cspan(L.mode),   cspan(tan_phi_), cspan(P.active)};
    const ContactOptions co{slip_.empty() ? 0.0 : scene_.fracture.contact_shear_stiffness,
                            contact_dt};
    for_rows(P.n, [&](std::size_t b, std::size_t e) {
      contact_forces(ci, co, mspan(slip_), mspan(P.fx), mspan(P.fy), b, e);
    });
  }
  if (consistent_ && !cons_rows_.empty()) {
    const ConsistencyInput ci{link_view(L),    cspan(P.volume), cspan(P.Pxx),    cspan(P.Pxy),
                              cspan(P.Pyx),    cspan(P.Pyy),    cspan(cons_rows_), cspan(cons_cx_),
                              cspan(cons_cy_)};
    for_rows(cons_rows_.size(), [&](std::size_t b, std::size_t e) {
      consistency_force(ci, mspan(P.fx), mspan(P.fy), b, e);
    });
  }
  for (std::size_t k = 0; k < load_particle_.size(); ++k) {
    P.fx[load_particle_[k]] += load_x_[k];
    P.fy[load_particle_[k]] += load_y_[k];
  }
  const double gx = scene_.physics.gravity[0], gy = scene_.physics.gravity[1];
  if (gx != 0 || gy != 0) {
    for_rows(P.n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        if (!P.active[i]) continue;
        P.fx[i] += P.mass[i] * gx;
        P.fy[i] += P.mass[i] * gy;
      }
    });
  }
  relief_w_ = 0;
  if (!relief_x_.empty() && stats_.steps < relief_steps_) {
    const double w = 1.0 - static_cast<double>(stats_.steps) / static_cast<double>(relief_steps_);
    relief_w_ = w;
    for_rows(P.n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        P.fx[i] += w * relief_x_[i];
        P.fy[i] += w * relief_y_[i];
      }
    });
  }
  if (!balance_x_.empty()) {
    const bool release = balance_D_.size() == P.n && P.D.size() == P.n;
    for_rows(P.n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        // a particle that lost a link since the balance: its force goes (for good)
        if (release && P.D[i] != balance_D_[i]) balance_x_[i] = balance_y_[i] = 0;
        P.fx[i] += balance_x_[i];
        P.fy[i] += balance_y_[i];
      }
    });
  }
  // The residual: unbalanced force over the free components, before damping.
  ResidualSums r = sum_rows<ResidualSums>(P.n, [&](std::size_t b, std::size_t e) {
    return residual_sums(cspan(P.fx), cspan(P.fy), cspan(P.sxx), cspan(P.syy), cspan(P.sxy),
                         cspan(P.volume), scene_.discretisation.spacing, cspan(free_), b, e);
  });
  for (const Constraint& c : constraints_) {
    const double fn = P.fx[c.particle] * c.nx + P.fy[c.particle] * c.ny;
    r.unbalanced -= fn * fn;
  }
  stats_.residual = r.scale > 0 ? std::sqrt(std::max(0.0, r.unbalanced) / r.scale)
                                : (r.unbalanced > 0 ? INFINITY : 0.0);
}

void MechanicsModel::kick(double dt) {
  Particles& P = state_.particles;
  const KickInput kin{cspan(P.fx), cspan(P.fy), cspan(P.mass), cspan(P.active)};
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    htmsph::kick(kin, 0.5 * dt, mspan(P.vx), mspan(P.vy), b, e);
  });
  apply_velocity_constraints();
  double ke = sum_rows<double>(P.n, [&](std::size_t b, std::size_t e) {
    return kinetic_energy(cspan(P.mass), cspan(P.vx), cspan(P.vy), cspan(P.active), b, e);
  });
  ++stats_.steps;
  stats_.peak_kinetic = std::max(stats_.peak_kinetic, ke);
  if (ke < previous_kinetic_ && rising_) {  // the previous step was a peak
    ++stats_.peaks;
    stats_.last_peak = previous_kinetic_;
    if (scene_.stages[stage_].kinetic_damping) {
      std::fill(P.vx.begin(), P.vx.end(), 0.0);
      std::fill(P.vy.begin(), P.vy.end(), 0.0);
      apply_velocity_constraints();  // prescribed velocities stay
      ke = 0;
    }
  }
  rising_ = ke > previous_kinetic_;
  previous_kinetic_ = ke;
  stats_.kinetic_energy = ke;
}

void MechanicsModel::save(StateRecord& out) const {
  for (const auto& [key, v] :
       {std::pair{"qxx", &qxx_}, {"qxy", &qxy_}, {"qyx", &qyx_}, {"qyy", &qyy_},
        {"qaxx", &qaxx_}, {"qaxy", &qaxy_}, {"qayx", &qayx_}, {"qayy", &qayy_},
        {"qcx0", &qcx0_}, {"qcx1", &qcx1_}, {"qcx2", &qcx2_}, {"qcy0", &qcy0_},
        {"qcy1", &qcy1_}, {"qcy2", &qcy2_}, {"rx0", &rx0_}, {"rx1", &rx1_}, {"rx2", &rx2_},
        {"ry0", &ry0_}, {"ry1", &ry1_}, {"ry2", &ry2_}, {"cons_cx", &cons_cx_},
        {"cons_cy", &cons_cy_},
        {"load_x", &load_x_}, {"load_y", &load_y_}, {"balance_x", &balance_x_},
        {"balance_y", &balance_y_}, {"balance_D", &balance_D_}, {"relief_x", &relief_x_},
        {"relief_y", &relief_y_}}) {
    out.put(key, *v);
  }
  // the tangential springs, sparse: the links that hold one and their (s_x, s_y)
  std::vector<std::uint32_t> slip_links;
  std::vector<double> slip_values;
  for (std::size_t k = 0; 2 * k < slip_.size(); ++k) {
    if (slip_[2 * k] == 0 && slip_[2 * k + 1] == 0) continue;
    slip_links.push_back(static_cast<std::uint32_t>(k));
    slip_values.push_back(slip_[2 * k]);
    slip_values.push_back(slip_[2 * k + 1]);
  }
  out.put("slip_links", slip_links);
  out.put("slip_values", slip_values);
  out.put("quad_on", quad_on_);
  out.put("surface_rows", surface_rows_);
  out.put("cons_rows", cons_rows_);
  out.put("load_particle", load_particle_);
  out.put("free", free_);
  std::vector<std::uint32_t> cp;
  std::vector<double> cnx, cny, cval;
  std::vector<std::uint8_t> cvel;
  for (const Constraint& c : constraints_) {
    cp.push_back(c.particle);
    cnx.push_back(c.nx);
    cny.push_back(c.ny);
    cval.push_back(c.value);
    cvel.push_back(c.velocity ? 1 : 0);
  }
  out.put("constraint_particle", cp);
  out.put("constraint_nx", cnx);
  out.put("constraint_ny", cny);
  out.put("constraint_value", cval);
  out.put("constraint_velocity", cvel);
  out.put("balance_pending", balance_pending_);
  std::string opened;
  for (const std::string& h : opened_) opened += h + "\n";
  out.put_text("opened", opened);
  out.put("relief_steps", relief_steps_);
  out.put("stage", static_cast<std::int64_t>(stage_));
  out.put("stats", std::vector<double>{stats_.kinetic_energy, stats_.peak_kinetic,
                                       stats_.last_peak, stats_.residual, stats_.work,
                                       stats_.coupling_work, relief_w_});
  out.put("stats_counts", std::vector<std::int64_t>{stats_.peaks, stats_.steps});
  out.put("previous_kinetic", previous_kinetic_);
  out.put("b_used", b_used_);
  out.put("trE_used", trE_used_);
  out.put("rising", rising_);
}

void MechanicsModel::load(const StateRecord& in) {
  for (const auto& [key, v] :
       {std::pair{"qxx", &qxx_}, {"qxy", &qxy_}, {"qyx", &qyx_}, {"qyy", &qyy_},
        {"qaxx", &qaxx_}, {"qaxy", &qaxy_}, {"qayx", &qayx_}, {"qayy", &qayy_},
        {"qcx0", &qcx0_}, {"qcx1", &qcx1_}, {"qcx2", &qcx2_}, {"qcy0", &qcy0_},
        {"qcy1", &qcy1_}, {"qcy2", &qcy2_}, {"rx0", &rx0_}, {"rx1", &rx1_}, {"rx2", &rx2_},
        {"ry0", &ry0_}, {"ry1", &ry1_}, {"ry2", &ry2_}}) {
    in.get_into(key, *v);  // sized by the constructor: the sizes must agree
  }
  cons_cx_ = in.get<double>("cons_cx");
  cons_cy_ = in.get<double>("cons_cy");
  load_x_ = in.get<double>("load_x");
  load_y_ = in.get<double>("load_y");
  balance_x_ = in.get<double>("balance_x");
  balance_y_ = in.get<double>("balance_y");
  // (a checkpoint written before balance_D was kept: no release, as the run it came from)
  balance_D_ = in.has("balance_D") ? in.get<double>("balance_D") : std::vector<double>{};
  relief_x_ = in.get<double>("relief_x");
  relief_y_ = in.get<double>("relief_y");
  in.get_into("quad_on", quad_on_);
  in.get_into("surface_rows", surface_rows_);
  cons_rows_ = in.get<std::uint32_t>("cons_rows");
  load_particle_ = in.get<std::uint32_t>("load_particle");
  free_ = in.get<std::uint8_t>("free");
  const auto& cp = in.get<std::uint32_t>("constraint_particle");
  const auto& cnx = in.get<double>("constraint_nx");
  const auto& cny = in.get<double>("constraint_ny");
  const auto& cval = in.get<double>("constraint_value");
  const auto& cvel = in.get<std::uint8_t>("constraint_velocity");
  if (cnx.size() != cp.size() || cny.size() != cp.size() || cval.size() != cp.size() ||
      cvel.size() != cp.size()) {
    throw CheckpointError("checkpoint section mechanics: constraint arrays of unequal length",
                          true);
  }
  constraints_.clear();
  for (std::size_t k = 0; k < cp.size(); ++k) {
    constraints_.push_back({cp[k], cnx[k], cny[k], cval[k], cvel[k] != 0});
  }
  balance_pending_ = in.get_bool("balance_pending");
  opened_.clear();
  std::istringstream opened(in.get_text("opened"));
  for (std::string h; std::getline(opened, h);) opened_.push_back(h);
  relief_steps_ = in.get_int("relief_steps");
  stage_ = static_cast<std::size_t>(in.get_int("stage"));
  const auto& st = in.get<double>("stats");
  const auto& sc = in.get<std::int64_t>("stats_counts");
  // 4 values: a checkpoint written before the work was kept (it counts from the resume).
  if ((st.size() != 4 && st.size() != 7) || sc.size() != 2) {
    throw CheckpointError("checkpoint section mechanics: stats of another length", true);
  }
  stats_ = MechanicsStats{st[0], st[1], st[2], sc[0], st[3], sc[1]};
  if (st.size() == 7) {
    stats_.work = st[4];
    stats_.coupling_work = st[5];
    relief_w_ = st[6];
  }
  if (in.has("b_used")) {
    const auto& b = in.get<double>("b_used");
    if (b.size() != b_used_.size()) {
      throw CheckpointError("checkpoint section mechanics: b_used holds " +
                                std::to_string(b.size()) + " values, not " +
                                std::to_string(b_used_.size()), true);
    }
    b_used_ = b;
    const auto& t = in.get<double>("trE_used");
    if (t.size() != b_used_.size()) {
      throw CheckpointError("checkpoint section mechanics: trE_used of another length", true);
    }
    trE_used_ = t;
  }
  previous_kinetic_ = in.get_double("previous_kinetic");
  rising_ = in.get_bool("rising");
  std::fill(slip_.begin(), slip_.end(), 0.0);
  if (in.has("slip_links")) {  // (a checkpoint from before the springs: none held)
    const auto& links = in.get<std::uint32_t>("slip_links");
    const auto& values = in.get<double>("slip_values");
    if (values.size() != 2 * links.size()) {
      throw CheckpointError("checkpoint section mechanics: slip_values holds " +
                                std::to_string(values.size()) + " values for " +
                                std::to_string(links.size()) + " links", true);
    }
    for (std::size_t q = 0; q < links.size(); ++q) {
      if (2 * static_cast<std::size_t>(links[q]) + 1 >= slip_.size()) {
        throw CheckpointError("checkpoint section mechanics: slip_links names link " +
                                  std::to_string(links[q]) + " of " +
                                  std::to_string(slip_.size() / 2), true);
      }
      slip_[2 * links[q]] = values[2 * q];
      slip_[2 * links[q] + 1] = values[2 * q + 1];
    }
  }
}

}  // namespace htmsph
