#include "engine/sim/diffusion_driver.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "engine/io/checkpoint_file.hpp"
#include "engine/links/links.hpp"
#include "engine/sim/run_error.hpp"

namespace htmsph {

DiffusionDriver::DiffusionDriver(const Scene& scene, const DiffusionOptions& options,
                                 SimState& state, DiffusionField field, bool broken)
    : scene_(scene), options_(options), state_(state), field_(std::move(field)) {
  const Particles& P = state_.particles;
  configure_scratch(scratch_, options.solver, options.method, scene.discretisation,
                    cspan(P.X), cspan(P.Y));
  const double t = scene.discretisation.thickness;
  area_.resize(P.n);
  for (std::size_t i = 0; i < P.n; ++i) area_[i] = P.volume[i] / t;
  capacity_.resize(P.n);
  conductivity_.resize(P.n);
  if (broken) broken_.resize(P.n);
  // The raw radial factor of every link, once (reference configuration).
  radial_ = link_radial_factors(state_, scene.discretisation, options.correction);
  for (auto* v : {&next_, &diag_}) v->assign(P.n, 0.0);
  clear_conditions();
  walls_changed();
}

bool DiffusionDriver::runs_in(std::size_t s) const {
  return scene_.stages[s].kind != StageKind::geostatic;
}

void DiffusionDriver::clear_conditions() {
  fixed_.assign(state_.particles.n, 0);
  source_.assign(state_.particles.n, 0.0);
  clear_conditions_of_walls();
}

void DiffusionDriver::clear_conditions_of_walls() {
  for (std::vector<double>& v : wall_values_) v.clear();
  std::fill(wall_insulated_.begin(), wall_insulated_.end(), 0);
  wall_holes_.clear();
}

namespace {

// The mirrors' index: the holes in scene order, then the rectangle's four sides, then its
// four corners (the images across two sides), named by their sides.
constexpr std::array<const char*, 4> kSides{"left", "right", "bottom", "top"};
constexpr std::array<std::array<std::size_t, 2>, 4> kCorners{{{0, 2}, {1, 2}, {0, 3}, {1, 3}}};

}  // namespace

std::string DiffusionDriver::wall_region(std::size_t index) const {
  const auto& holes = scene_.domain.holes;
  if (index < holes.size()) return "wall:" + holes[index].name;
  index -= holes.size();
  if (index < kSides.size()) return kSides.at(index);
  const auto& c = kCorners.at(index - kSides.size());
  return std::string("corner:") + kSides[c[0]] + "-" + kSides[c[1]];
}

void DiffusionDriver::hold_corners(const std::array<std::uint8_t, 4>& side_kind,
                                   const std::array<const Boundary*, 4>& side_held,
                                   const ValueAt& value) {
  for (const auto& c : kCorners) {
    if (side_kind[c[0]] == 0 || side_kind[c[1]] == 0) continue;
    Boundary b;
    b.region = std::string("corner:") + kSides[c[0]] + "-" + kSides[c[1]];
    const std::size_t h = hold_at_wall(b);
    // one side held: the double image continues the field oddly about the held side's
    // value; none or both (two held values meet: the mean of the two orders) evenly
    const int held = (side_kind[c[0]] == 1 ? 1 : 0) + (side_kind[c[1]] == 1 ? 1 : 0);
    wall_insulated_[h] = held == 1 ? 0 : 1;
    if (held != 1) {
      wall_values_[h].clear();
      continue;
    }
    const Boundary& from = *side_held[side_kind[c[0]] == 1 ? c[0] : c[1]];
    const std::span<const std::uint32_t> rows = mirrors_[h]->rows();
    for (std::size_t r = 0; r < rows.size(); ++r) wall_values_[h][r] = value(rows[r], from);
  }
}

std::size_t DiffusionDriver::hold_at_wall(const Boundary& b) {
  const auto& holes = scene_.domain.holes;
  const std::size_t count = holes.size() + kSides.size() + kCorners.size();
  std::size_t h = 0;
  while (h < count && wall_region(h) != b.region) ++h;
  // the scene's reader allows at = "wall" on a hole's wall and a rectangle's side only
  if (h == count) {
    throw std::invalid_argument("at = \"wall\" on " + b.region + ", not a hole's wall or a side");
  }
  if (mirrors_.size() != count) {
    mirrors_.resize(count), wall_values_.resize(count), wall_insulated_.resize(count, 0);
  }
  if (!mirrors_[h]) {
    const SphKernel kernel = sph_kernel_of(scene_.discretisation);
    if (h < holes.size()) {
      mirrors_[h].emplace(state_, holes[h], kernel, area_);
    } else if (h < holes.size() + kSides.size()) {
      mirrors_[h].emplace(state_, scene_.domain, b.region, kernel, area_);
    } else {
      const auto& c = kCorners[h - holes.size() - kSides.size()];
      mirrors_[h].emplace(state_, scene_.domain, kSides[c[0]], kSides[c[1]], kernel, area_);
    }
  }
  const auto index = static_cast<std::int32_t>(h);
  if (std::find(wall_holes_.begin(), wall_holes_.end(), index) == wall_holes_.end()) {
    wall_holes_.push_back(index);
  }
  wall_values_[h].resize(mirrors_[h]->rows().size());
  return h;
}

bool DiffusionDriver::wall_terms(const DiffusionOperator& o, std::span<const double> phi) {
  if (wall_holes_.empty()) return false;
  const Particles& P = state_.particles;
  if (wall_diag_.size() != P.n) {
    wall_diag_.assign(P.n, 0.0);
    wall_b_.assign(P.n, 0.0);
    wall_off_.assign(state_.links.size(), 0.0);
  }
  // every built mirror's entries cleared (a wall of an earlier stage leaves none), then the
  // walls of this stage added
  for (const auto& m : mirrors_) {
    if (m) m->clear(o, wall_diag_, wall_off_, wall_b_);
  }
  for (const std::int32_t h : wall_holes_) {
    mirrors_[static_cast<std::size_t>(h)]->add(o, cspan(P.volume), cspan(fixed_), phi,
                                               cspan(wall_values_[static_cast<std::size_t>(h)]),
                                               wall_diag_, wall_off_, wall_b_, cspan(norm_),
                                               wall_insulated_[static_cast<std::size_t>(h)] != 0);
  }
  return true;
}

void DiffusionDriver::walls_changed() {
  // the rows near any wall of the stage, each once (two walls' rows meet at a corner)
  wall_rows_.clear();
  for (const std::int32_t h : wall_holes_) {
    const auto rows = mirrors_[static_cast<std::size_t>(h)]->rows();
    wall_rows_.insert(wall_rows_.end(), rows.begin(), rows.end());
  }
  std::sort(wall_rows_.begin(), wall_rows_.end());
  wall_rows_.erase(std::unique(wall_rows_.begin(), wall_rows_.end()), wall_rows_.end());
  normalise_links();
}

int DiffusionDriver::side_index(const std::string& region) {
  for (std::size_t k = 0; k < kSides.size(); ++k) {
    if (region == kSides[k]) return static_cast<int>(k);
  }
  return -1;
}

bool DiffusionDriver::fixes(BcField f) const {
  return std::find(field_.fixed.begin(), field_.fixed.end(), f) != field_.fixed.end();
}

std::vector<std::uint32_t> DiffusionDriver::members(const Boundary& b) const {
  const Particles& P = state_.particles;
  const int bit = state_.groups.bit(b.region);
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < P.n; ++i) {
    if (P.in_group(i, bit) && (P.active.empty() || P.active[i] != 0)) {
      out.push_back(static_cast<std::uint32_t>(i));
    }
  }
  return out;
}

void DiffusionDriver::scale_capacity(double factor) {
  for (double& c : capacity_) c /= factor;
}

DiffusionOperator DiffusionDriver::op() const {
  DiffusionOperator o = op(cspan(conductivity_));
  o.broken_conductivity = cspan(broken_);
  return o;
}

DiffusionOperator DiffusionDriver::op(std::span<const double> conductivity) const {
  const Links& L = state_.links;
  return DiffusionOperator{cspan(L.offsets),
                           cspan(L.neighbour),
                           cspan(L.intact),
                           options_.normalise ? cspan(normalised_) : cspan(radial_),
                           cspan(area_),
                           conductivity,
                           cspan(state_.particles.active),
                           options_.link_mean};
}

void DiffusionDriver::normalise_links() {
  if (!options_.normalise) return;
  const Particles& P = state_.particles;
  const Links& L = state_.links;
  norm_.assign(P.n, 0.0);
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      if (!takes_part(cspan(P.active), i)) continue;
      double n = 0;
      for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
        const std::uint32_t j = L.neighbour[k];
        if (!takes_part(cspan(P.active), j)) continue;
        const double dx = P.X[j] - P.X[i], dy = P.Y[j] - P.Y[i];
        n += area_[j] * radial_[k] * (dx * dx + dy * dy);
      }
      norm_[i] = 0.25 * n;
    }
  });
  for (const std::int32_t h : wall_holes_) mirrors_[static_cast<std::size_t>(h)]->add_moments(norm_);
  // a row without a neighbour keeps its (zero) factors
  for (double& n : norm_) n = n > 0 ? n : 1.0;
  normalised_.resize(radial_.size());
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      for (std::uint32_t k = L.offsets[i]; k < L.offsets[i + 1]; ++k) {
        normalised_[k] = radial_[k] / std::sqrt(norm_[i] * norm_[L.neighbour[k]]);
      }
    }
  });
}

void DiffusionDriver::advance(std::vector<double>& phi, std::span<const double> source,
                              double dt, DiffusionStats& stats) {
  if (options_.method != DiffusionMethod::explicit_euler) {
    solve(phi, source, dt, options_.method == DiffusionMethod::steady, stats);
    return;
  }
  const Particles& P = state_.particles;
  const DiffusionOperator o = op();
  if (wall_terms(o, cspan(phi))) {  // the walls' share of the rate, from the current phi
    wall_source_.assign(source.begin(), source.end());
    add_wall_rate(o, cspan(wall_rows_), cspan(phi), cspan(wall_diag_), cspan(wall_off_),
                  cspan(wall_b_), wall_source_);
    source = cspan(wall_source_);
  }
  // the neighbours' records first (phi, area, conductivities), then the link sums read them
  const std::span<double> rec = records();
  for_rows(P.n, [&](std::size_t b, std::size_t e) { pack_diffusion(o, cspan(phi), rec, b, e); });
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    diffusion_explicit(o, cspan(phi), cspan(P.volume), cspan(capacity_), source, cspan(fixed_),
                       dt, mspan(next_), b, e, rec);
  });
  phi.swap(next_);
  stats.iterations = 0;
  stats.residual = 0;
}

void DiffusionDriver::solve(std::vector<double>& phi, std::span<const double> source, double dt,
                            bool steady, DiffusionStats& stats) {
  const Particles& P = state_.particles;
  for (std::size_t i = 0; i < P.n; ++i) diag_[i] = steady ? 0.0 : capacity_[i] / dt;
  DiffusionSystem sys{op(), cspan(P.volume), cspan(diag_), cspan(fixed_)};
  if (wall_terms(sys.op, cspan(phi))) {
    sys.wall_diag = cspan(wall_diag_);
    sys.wall_off = cspan(wall_off_);
    wall_source_.assign(source.begin(), source.end());
    for (std::size_t i = 0; i < P.n; ++i) wall_source_[i] += wall_b_[i];
    source = cspan(wall_source_);
  }
  const DiffusionSolveResult res = solve_diffusion_system(
      sys, mspan(phi), source, options_.tolerance, scratch_, steady ? 0.0 : dt);
  stats.iterations = res.iterations;
  stats.total_iterations += res.iterations;
  stats.residual = res.residual;
  if (!res.converged) {
    std::ostringstream m;
    m << "step " << state_.step << ": the " << (steady ? "steady" : "implicit") << " "
      << field_.name << " solve did not converge in " << res.iterations
      << " CG iterations (|r|/|b| = " << res.residual << ", tolerance " << options_.tolerance
      << ")" << (steady ? ": " + field_.steady_hint : "");
    throw RunError(m.str());
  }
}

double DiffusionDriver::update_source(const IncrementSource& in, std::span<double> strain,
                                      bool rates, std::span<const double> extra, double dt,
                                      std::vector<double>& rate,
                                      std::vector<double>& out) const {
  const Particles& P = state_.particles;
  for_rows(P.n, [&](std::size_t b, std::size_t e) {
    if (rates) {
      if (!strain.empty()) {
        volumetric_strain(cspan(P.Fxx), cspan(P.Fxy), cspan(P.Fyx), cspan(P.Fyy), strain, b, e);
      }
      increment_source(in, dt, mspan(rate), b, e);
    }
    for (std::size_t i = b; i < e; ++i) {
      if (!rates || !free_row(i)) rate[i] = 0;
      out[i] = source_[i] + rate[i] + (extra.empty() ? 0.0 : extra[i]);
    }
  });
  if (!rates) return 0.0;
  return dt * sum_rows<double>(P.n, [&](std::size_t b, std::size_t e) {
    double s = 0;
    for (std::size_t i = b; i < e; ++i) s += rate[i];
    return s;
  });
}

void DiffusionDriver::save(StateRecord& out, const DiffusionKeys& keys) const {
  out.put(keys.fixed_value, fixed_value_);
  out.put("source", source_);
  out.put(keys.conductivity, conductivity_);
  if (*keys.broken_conductivity != '\0') out.put(keys.broken_conductivity, broken_);
  out.put("fixed", fixed_);
  if (!wall_holes_.empty()) {
    // the walls' values, per wall in wall_holes_'s order, per row of its mirror
    std::vector<double> values;
    for (const std::int32_t h : wall_holes_) {
      if (wall_insulated_[static_cast<std::size_t>(h)] != 0) continue;  // holds no value
      const std::vector<double>& v = wall_values_[static_cast<std::size_t>(h)];
      values.insert(values.end(), v.begin(), v.end());
    }
    out.put("wall_value", values);
    out.put("wall_holes", std::vector<double>(wall_holes_.begin(), wall_holes_.end()));
    std::vector<std::uint8_t> insulated;
    for (const std::int32_t h : wall_holes_) insulated.push_back(wall_insulated_[static_cast<std::size_t>(h)]);
    out.put("wall_insulated", insulated);
  }
  save_start_guess(out, scratch_);
}

void DiffusionDriver::load(const StateRecord& in, const DiffusionKeys& keys) {
  fixed_value_ = in.get<double>(keys.fixed_value);
  source_ = in.get<double>("source");
  conductivity_ = in.get<double>(keys.conductivity);
  if (*keys.broken_conductivity != '\0') broken_ = in.get<double>(keys.broken_conductivity);
  fixed_ = in.get<std::uint8_t>("fixed");
  clear_conditions_of_walls();
  if (in.has("wall_value") && in.has("wall_holes")) {
    const auto& holes = scene_.domain.holes;
    const std::vector<double> values = in.get<double>("wall_value");
    const std::vector<double> walls = in.get<double>("wall_holes");
    const std::vector<std::uint8_t> insulated =
        in.has("wall_insulated") ? in.get<std::uint8_t>("wall_insulated")
                                 : std::vector<std::uint8_t>(walls.size(), 0);
    if (insulated.size() != walls.size()) {
      throw CheckpointError("checkpoint section " + in.name +
                                ": wall_insulated of another length than wall_holes",
                            true);
    }
    const bool sides = scene_.domain.shape == DomainShape::rectangle;
    std::size_t at = 0;
    for (std::size_t w = 0; w < walls.size(); ++w) {
      const double h = walls[w];
      if (!(h >= 0) ||
          h >= static_cast<double>(holes.size() + (sides ? kSides.size() + kCorners.size() : 0)) ||
          h != std::floor(h)) {
        throw CheckpointError("checkpoint section " + in.name +
                                  ": wall_holes names no hole or side of the scene",
                              true);
      }
      Boundary b;
      b.region = wall_region(static_cast<std::size_t>(h));
      const std::size_t index = hold_at_wall(b);
      wall_insulated_[index] = insulated[w] != 0 ? 1 : 0;
      if (wall_insulated_[index] != 0) wall_values_[index].clear();  // none held
      std::vector<double>& v = wall_values_[index];
      if (values.size() - at < v.size()) break;
      std::copy_n(values.begin() + static_cast<std::ptrdiff_t>(at), v.size(), v.begin());
      at += v.size();
    }
    if (at != values.size()) {
      throw CheckpointError("checkpoint section " + in.name +
                                ": wall_value does not match the walls' rows (" +
                                std::to_string(values.size()) + " values, " +
                                std::to_string(at) + " rows)",
                            true);
    }
  }
  walls_changed();  // the walls held at the checkpoint's stage
  load_start_guess(in, scratch_);
}

}  // namespace htmsph
