#include "engine/validate/validate.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ostream>
#include <sstream>

#include "engine/scene/load.hpp"

namespace htmsph::validate {

namespace {

std::string known_names() {
  std::string s;
  for (const auto& c : cases()) s += (s.empty() ? "" : ", ") + c.name;
  return s;
}

std::string fmt_e(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3e", v);
  return b;
}

}  // namespace

const std::vector<CaseInfo>& cases() {
  static const std::vector<CaseInfo> list = [] {
    std::vector<CaseInfo> v;
    for (const auto& [info, fn] : case_table()) v.push_back(info);
    return v;
  }();
  return list;
}

bool Report::passed() const {
  for (const auto& r : rows) {
    if (!r.pass) return false;
  }
  return true;
}

CaseContext::CaseContext(bool quick, int threads, std::filesystem::path dir, const CaseInfo& info, int n,
                         const Method* method)
    : quick_(quick),
      threads_(threads),
      dir_(std::move(dir)),
      name_(info.name),
      length_(info.length),
      n_(n),
      method_(method) {}

std::unique_ptr<Simulation> CaseContext::load(const std::string& scene,
                                              const std::vector<std::string>& overrides, bool with_method) {
  const std::string_view text = embedded_scene(scene);
  if (text.empty()) throw std::logic_error("validate: no embedded scene '" + scene + "'");
  const std::string file = scene == "kirsch_hole" ? "scenarios/kirsch_hole.toml"
                                                  : "scenarios/validation/" + scene + ".toml";
  std::vector<std::string> all = overrides;
  if (method_ && method_->overrides) {
    for (auto& o : method_->overrides(spacing())) {
      const bool time_key = o.rfind("heat.method", 0) == 0 || o.rfind("heat.dt", 0) == 0 ||
                            o.rfind("seepage.method", 0) == 0 || o.rfind("seepage.dt", 0) == 0 ||
                            o.rfind("stage", 0) == 0;
      if (with_method || !time_key) all.push_back(std::move(o));
    }
  }
  auto sim = std::make_unique<Simulation>(parse_scene(text, file, all));
  particles_ = std::max(particles_, sim->state().particles.n);
  return sim;
}

RunSummary CaseContext::run(Simulation& sim, const std::function<void()>& after_step) {
  RunOptions o;
  o.out_dir = dir_ / (name_ + "_" + std::to_string(runs_++));
  o.threads = threads_;
  o.after_step = after_step;
  struct Remove {
    std::filesystem::path p;
    ~Remove() {
      std::error_code ec;
      std::filesystem::remove_all(p, ec);
    }
  } remove{o.out_dir};
  return sim.run(o);
}

std::unique_ptr<Simulation> CaseContext::run(const std::string& scene,
                                             const std::vector<std::string>& overrides, RunSummary* summary,
                                             bool with_method) {
  auto sim = load(scene, overrides, with_method);
  const RunSummary s = run(*sim);
  if (summary) *summary = s;
  return sim;
}

Row make_row(const std::string& field, const std::string& size, const ErrorSum& s, double max_scale,
             Norm checked, double tolerance, Bound bound) {
  Row r;
  r.bound = bound;
  r.field = field;
  r.size = size;
  r.l2 = s.r2 > 0 ? std::sqrt(s.e2 / s.r2) : INFINITY;
  r.max = max_scale > 0 ? s.emax / max_scale : s.emax_local;
  r.checked = checked;
  r.tolerance = tolerance;
  const double v = checked == Norm::l2 ? r.l2 : r.max;
  r.pass = std::isfinite(v) && v <= tolerance;
  return r;
}

namespace {

const char* bound_name(Bound b) { return b == Bound::target ? "target" : "regression"; }

void check_names(const std::vector<std::string>& only) {
  for (const auto& name : only) {
    bool known = false;
    for (const auto& c : cases()) known = known || c.name == name;
    if (!known) {
      throw ValidateError("--case: found '" + name + "'; allowed: " + known_names());
    }
  }
}

bool chosen(const std::vector<std::string>& only, const std::string& name) {
  return only.empty() || std::find(only.begin(), only.end(), name) != only.end();
}

struct WorkDir {
  std::filesystem::path dir;
  bool own = false;
  explicit WorkDir(const std::filesystem::path& given) : dir(given), own(given.empty()) {
    if (own) {
      dir = std::filesystem::temp_directory_path() / ("htmsph_validate_" + std::to_string(::getpid()));
    }
    std::filesystem::create_directories(dir);
  }
  ~WorkDir() {
    std::error_code ec;
    if (own) std::filesystem::remove_all(dir, ec);
  }
};

/// One run of a case: its rows with the case's name, cost and spacing; a run that throws
/// (a diverged run, a method the scene format refuses) gives one failed row naming why.
std::vector<Row> run_case(const CaseInfo& info, const CaseFunction& fn, CaseContext& ctx,
                          const std::string& method) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Row> rows;
  try {
    rows = fn(ctx);
  } catch (const std::exception& e) {
    Row r;
    std::string what = e.what();
    if (const auto nl = what.find('\n'); nl != std::string::npos) what.resize(nl);
    r.field = "run failed: " + what;
    r.size = "n = " + std::to_string(ctx.n());
    r.l2 = r.max = INFINITY;
    r.pass = false;
    rows.push_back(std::move(r));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (auto& r : rows) {
    r.case_name = info.name;
    r.wall_seconds = wall;
    r.particles = ctx.particles();
    r.dx = ctx.spacing();
    r.method = method;
  }
  return rows;
}

}  // namespace

Report run_validation(const Options& options) {
  check_names(options.only);
  const auto t_all = std::chrono::steady_clock::now();
  const WorkDir work(options.work_dir);
  Report report;
  for (const auto& [info, fn] : case_table()) {
    if (!chosen(options.only, info.name)) continue;
    if (options.log) {
      *options.log << "validate: " << info.name << " (" << (options.quick ? info.quick_size : info.full_size)
                   << ") ..." << std::endl;
    }
    CaseContext ctx(options.quick, options.threads, work.dir, info, options.quick ? info.quick_n : info.full_n);
    for (auto& r : run_case(info, fn, ctx, "default")) {
      if (options.tolerance_factor != 1) {
        r.tolerance *= options.tolerance_factor;
        const double v = r.checked == Norm::l2 ? r.l2 : r.max;
        r.pass = std::isfinite(v) && v <= r.tolerance;
      }
      report.rows.push_back(std::move(r));
    }
  }
  report.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();
  return report;
}

double fit_order(const std::vector<double>& dx, const std::vector<double>& error, int* used) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int m = 0;
  for (std::size_t k = 0; k < dx.size() && k < error.size(); ++k) {
    if (!(dx[k] > 0) || !(error[k] > 0) || !std::isfinite(error[k]) || !std::isfinite(dx[k])) continue;
    const double x = std::log(dx[k]), y = std::log(error[k]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
    ++m;
  }
  if (used) *used = m;
  const double den = m * sxx - sx * sx;
  if (m < 2 || !(std::abs(den) > 1e-12 * std::max(1.0, m * sxx))) return NAN;
  return (m * sxy - sx * sy) / den;
}

ConvergenceReport run_convergence(const ConvergenceOptions& options) {
  check_names(options.only);
  const auto t_all = std::chrono::steady_clock::now();
  const WorkDir work(options.work_dir);
  ConvergenceReport report;
  const Method default_method{"default", nullptr};
  for (const auto& [info, fn] : case_table()) {
    if (!chosen(options.only, info.name)) continue;
    std::vector<const Method*> methods{&default_method};
    if (!options.quick) {
      for (const auto& m : info.methods) methods.push_back(&m);
    }
    std::vector<int> levels = info.levels;
    if (options.quick && levels.size() > 2) levels.resize(2);
    for (const Method* m : methods) {
      std::vector<Row> mine;
      double method_wall = 0;
      for (const int n : levels) {
        if (options.log) {
          *options.log << "convergence: " << info.name << " [" << m->name << "] n = " << n << " (dx = "
                       << fmt_e(info.length / n) << " m) ..." << std::flush;
        }
        CaseContext ctx(false, options.threads, work.dir, info, n, m->overrides ? m : nullptr);
        std::vector<Row> rows = run_case(info, fn, ctx, m->name);
        if (options.log) *options.log << " " << fmt_e(rows.empty() ? 0.0 : rows[0].wall_seconds) << " s" << std::endl;
        if (!rows.empty()) method_wall += rows[0].wall_seconds;
        for (auto& r : rows) mine.push_back(r);
      }
      // One fit per field, over the levels in order.
      std::vector<std::string> fields;
      for (const auto& r : mine) {
        if (r.field.rfind("run failed", 0) == 0) continue;
        if (std::find(fields.begin(), fields.end(), r.field) == fields.end()) fields.push_back(r.field);
      }
      for (const auto& f : fields) {
        std::vector<double> dx, l2, mx;
        OrderFit fit{info.name, m->name, f};
        for (const auto& r : mine) {
          if (r.field != f) continue;
          dx.push_back(r.dx), l2.push_back(r.l2), mx.push_back(r.max);
          fit.finest_l2 = r.l2;
        }
        fit.order = fit_order(dx, l2, &fit.points);
        fit.order_max = fit_order(dx, mx);
        fit.wall_seconds = method_wall;
        report.fits.push_back(fit);
      }
      for (auto& r : mine) report.rows.push_back(std::move(r));
    }
  }
  report.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();
  return report;
}

const std::vector<StabilityMethod>& stability_methods() {
  static const std::vector<StabilityMethod> m{
      {"mechanics_explicit", "default", {}},
      {"mechanics_explicit", "nu_0.4", {"materials.rock.poisson_ratio=0.4"}},
      {"mechanics_explicit", "nu_0.45", {"materials.rock.poisson_ratio=0.45"}},
      {"mechanics_explicit", "nu_0.49", {"materials.rock.poisson_ratio=0.49"}},
      {"mechanics_explicit", "nu_0.499", {"materials.rock.poisson_ratio=0.499"}},
      {"mechanics_explicit", "wendland_c2", {"discretisation.kernel=\"wendland_c2\""}},
      {"mechanics_explicit", "support_2.0", {"discretisation.support_factor=2.0"}},
      {"mechanics_explicit", "support_2.5", {"discretisation.support_factor=2.5"}},
      {"mechanics_explicit", "no_correction", {"discretisation.gradient_correction=false"}},
      {"mechanics_explicit", "hourglass_1", {"mechanics.hourglass=1.0"}},
      {"mechanics_explicit", "hourglass_10", {"mechanics.hourglass=10.0"}},
      {"mechanics_explicit", "green_lagrange", {"mechanics.strain=\"green_lagrange\""}},
      // Heat: a uniform block (scenarios/validation/stability_heat.toml).
      {"heat_explicit", "heat_default", {}},
      {"heat_explicit", "heat_wendland_c2", {"discretisation.kernel=\"wendland_c2\""}},
      {"heat_explicit", "heat_support_2.0", {"discretisation.support_factor=2.0"}},
      {"heat_explicit", "heat_support_2.5", {"discretisation.support_factor=2.5"}},
      {"heat_explicit", "heat_correction", {"heat.correction=true"}},
      {"heat_explicit", "heat_hexagonal", {"discretisation.lattice=\"hexagonal\""}},
      {"heat_explicit", "heat_contrast_100", {"materials.band.thermal_conductivity=100.0"}},
      {"heat_explicit", "heat_capacity_contrast_100",
       {"materials.rock.density=0.01", "materials.rock.thermal_conductivity=0.01"}},
      {"heat_explicit", "heat_capacity_contrast_100_harmonic",
       {"materials.rock.density=0.01", "materials.rock.thermal_conductivity=0.01",
        "heat.link_mean=\"harmonic\""}},
      // Seepage: a band across the block (scenarios/validation/stability_seepage.toml) with
      // a contrast of kappa alone (D_h contrast as large), or of kappa and storage together
      // (a porous, permeable layer in tight rock: the same D_h in both).
      {"seepage_explicit", "seepage_default", {}},
      {"seepage_explicit", "seepage_correction", {"seepage.correction=true"}},
      {"seepage_explicit", "kappa_contrast_10", {"materials.band.hydraulic_conductivity=10.0"}},
      {"seepage_explicit", "kappa_contrast_100", {"materials.band.hydraulic_conductivity=100.0"}},
      {"seepage_explicit", "kappa_contrast_1e4", {"materials.band.hydraulic_conductivity=1.0e4"}},
      {"seepage_explicit", "kappa_contrast_100_harmonic",
       {"materials.band.hydraulic_conductivity=100.0", "seepage.link_mean=\"harmonic\""}},
      {"seepage_explicit", "storage_contrast_10",
       {"materials.rock.porosity=0.05", "materials.rock.hydraulic_conductivity=0.1"}},
      {"seepage_explicit", "storage_contrast_100",
       {"materials.rock.porosity=0.005", "materials.rock.hydraulic_conductivity=0.01"}},
      {"seepage_explicit", "storage_contrast_100_harmonic",
       {"materials.rock.porosity=0.005", "materials.rock.hydraulic_conductivity=0.01",
        "seepage.link_mean=\"harmonic\""}},
  };
  return m;
}

namespace {

/// splitmix64 in [-1, 1): the same noise on every platform.
struct Noise {
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  double operator()() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53 * 2 - 1;
  }
};

/// The largest deviation of a field from its mean (the diffusion cases' amplitude).
double spread(const std::vector<double>& v) {
  double mean = 0;
  for (const double x : v) mean += x;
  mean /= static_cast<double>(std::max<std::size_t>(v.size(), 1));
  double d = 0;
  for (const double x : v) d = std::isfinite(x) && std::isfinite(d) ? std::max(d, std::abs(x - mean)) : NAN;
  return d;
}

/// One run of a stability case at step factor f: "" when it stays bounded, else how it
/// ended. `dt` receives the engine's step.
///   mechanics_explicit: every particle's velocity noise of up to 1 mm/s, masses / f^2;
///   heat_explicit, seepage_explicit: noise of +-1 K / +-1 MPa on T / p, capacities / f.
std::string stability_run(const StabilityMethod& method, double f, int threads,
                          const std::filesystem::path& dir, double* dt) {
  const bool mech = method.case_name == "mechanics_explicit";
  const bool heat = method.case_name == "heat_explicit";
  const std::string scene = mech ? "stability_block" : heat ? "stability_heat" : "stability_seepage";
  const std::string_view text = embedded_scene(scene);
  Simulation sim(parse_scene(text, "scenarios/validation/" + scene + ".toml", method.overrides));
  Particles& P = sim.mutable_state().particles;
  Noise next;
  std::vector<double>& field = heat ? P.T : P.p;
  double a0 = 0;
  if (mech) {
    for (std::size_t i = 0; i < P.n; ++i) {
      P.vx[i] = 1e-3 * next();
      P.vy[i] = 1e-3 * next();
      a0 = std::max(a0, std::hypot(P.vx[i], P.vy[i]));
      P.mass[i] /= f * f;
    }
  } else {
    for (std::size_t i = 0; i < P.n; ++i) field[i] += (heat ? 1.0 : 1.0e6) * next();
    a0 = spread(field);
    sim.scale_capacities(heat ? f : 1.0, heat ? 1.0 : f);
  }
  RunOptions o;
  o.out_dir = dir / "stability_run";
  o.threads = threads;
  std::string how;
  try {
    const RunSummary s = sim.run(o);
    if (dt && s.steps > 0) *dt = s.time / static_cast<double>(s.steps);
    double a = 0;
    if (mech) {
      for (std::size_t i = 0; i < P.n; ++i) {
        const double v = std::hypot(P.vx[i], P.vy[i]);
        a = std::isfinite(v) && std::isfinite(a) ? std::max(a, v) : NAN;
      }
    } else {
      a = spread(field);
    }
    if (!std::isfinite(a)) {
      how = mech ? "non-finite velocity" : heat ? "non-finite temperature" : "non-finite pore pressure";
    } else if (a > 10 * a0) {
      how = std::string(mech ? "velocity" : heat ? "temperature spread" : "pressure spread") + " grew " +
            fmt_e(a / a0) + "x";
    }
  } catch (const std::exception& e) {
    how = e.what();
    for (const char* cut : {"\n", ": likely", " since the stage began"}) {
      if (const auto k = how.find(cut); k != std::string::npos) how.resize(k);
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(o.out_dir, ec);
  return how;
}

}  // namespace

StabilityReport run_stability(const StabilityOptions& options, const std::vector<std::string>& only) {
  std::string known;
  for (const auto& m : stability_methods()) known += (known.empty() ? "" : ", ") + m.method;
  auto picked = [&only](const StabilityMethod& m) {
    return only.empty() || std::find(only.begin(), only.end(), m.method) != only.end() ||
           std::find(only.begin(), only.end(), m.case_name) != only.end();
  };
  for (const auto& n : only) {
    bool ok = false;
    for (const auto& m : stability_methods()) ok = ok || m.method == n || m.case_name == n;
    if (!ok) {
      throw ValidateError("--case: found '" + n + "'; allowed (with --stability): mechanics_explicit, "
                          "heat_explicit, seepage_explicit (all of a case's methods) or a method: " + known);
    }
  }
  const auto t_all = std::chrono::steady_clock::now();
  const WorkDir work(options.work_dir);
  StabilityReport report;
  for (const auto& method : stability_methods()) {
    if (!picked(method)) continue;
    const auto t0 = std::chrono::steady_clock::now();
    StabilityRow row;
    row.case_name = method.case_name;
    row.method = method.method;
    double dt = 0;
    auto run = [&](double f, double* out_dt) { return stability_run(method, f, options.threads, work.dir, out_dt); };
    // Bracket [lo, hi] with lo stable and hi not: from 0.25 and 16, lo halved down to
    // 1/256 of the limit while it is unstable (a predicted limit that is not safe).
    double lo = 0.25, hi = 16.0;
    std::string lo_how = run(lo, &dt);
    std::string hi_how;
    while (!lo_how.empty() && lo > 1.0 / 256) {
      hi = lo, hi_how = lo_how;
      lo /= 2;
      lo_how = run(lo, nullptr);
    }
    if (hi_how.empty()) hi_how = run(hi, nullptr);
    if (!lo_how.empty()) {
      row.ratio = 0;  // unstable even at 1/256 of the limit
      row.fails_by = lo_how;
    } else if (hi_how.empty()) {
      row.ratio = hi;
      row.fails_by = "stable up to 16x";
    } else {
      for (int k = 0; k < options.iterations; ++k) {
        const double mid = std::sqrt(lo * hi);
        std::string how = run(mid, nullptr);
        if (how.empty()) {
          lo = mid;
        } else {
          hi = mid, hi_how = how;
        }
      }
      row.ratio = lo;
      row.fails_by = hi_how;
    }
    row.predicted_dt = dt;
    row.largest_stable_dt = row.ratio * dt;
    row.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (options.log) {
      *options.log << "stability: " << row.case_name << " " << row.method << ": largest stable factor "
                   << row.ratio << " (" << row.fails_by << ")" << std::endl;
    }
    report.rows.push_back(row);
  }
  report.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();
  return report;
}

std::string format_stability_csv(const StabilityReport& report) {
  std::ostringstream o;
  o << "case,method,predicted_dt,largest_stable_dt,ratio,fails_by,wall_s\n";
  o.precision(6);
  for (const auto& r : report.rows) {
    std::string how = r.fails_by;
    std::replace(how.begin(), how.end(), '"', '\'');
    o << r.case_name << "," << r.method << "," << r.predicted_dt << "," << r.largest_stable_dt << "," << r.ratio
      << ",\"" << how << "\"," << r.wall_seconds << "\n";
  }
  return o.str();
}

std::string format_stability_table(const StabilityReport& report) {
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%-18s %-36s %12s %12s %8s  %s\n", "case", "method", "predicted dt",
                "largest dt", "ratio", "fails by");
  o << line;
  for (const auto& r : report.rows) {
    std::snprintf(line, sizeof line, "%-18s %-36s %12s %12s %8.3f  %s\n", r.case_name.c_str(), r.method.c_str(),
                  fmt_e(r.predicted_dt).c_str(), fmt_e(r.largest_stable_dt).c_str(), r.ratio, r.fails_by.c_str());
    o << line;
  }
  std::snprintf(line, sizeof line, "%zu methods, %.1f s\n", report.rows.size(), report.wall_seconds);
  o << line;
  return o.str();
}

std::string format_convergence_csv(const ConvergenceReport& report) {
  std::ostringstream o;
  o << "case,method,dx,particles,field,l2,max,wall_s\n";
  o.precision(6);
  for (const auto& r : report.rows) {
    std::string field = r.field;
    std::replace(field.begin(), field.end(), '"', '\'');
    o << r.case_name << "," << r.method << "," << r.dx << "," << r.particles << ",\"" << field << "\"," << r.l2
      << "," << r.max << "," << r.wall_seconds << "\n";
  }
  return o.str();
}

std::string format_orders_csv(const ConvergenceReport& report) {
  std::ostringstream o;
  o << "case,method,field,order_l2,order_max,points,finest_l2,wall_s\n";
  o.precision(6);
  for (const auto& f : report.fits) {
    o << f.case_name << "," << f.method << ",\"" << f.field << "\"," << f.order << "," << f.order_max << ","
      << f.points << "," << f.finest_l2 << "," << f.wall_seconds << "\n";
  }
  return o.str();
}

std::string format_orders_table(const ConvergenceReport& report) {
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%-17s %-18s %-30s %8s %8s %6s %11s %9s\n", "case", "method", "field",
                "order L2", "order max", "levels", "finest L2", "wall s");
  o << line;
  for (const auto& f : report.fits) {
    std::snprintf(line, sizeof line, "%-17s %-18s %-30s %8.2f %8.2f %6d %11s %9.1f\n", f.case_name.c_str(),
                  f.method.c_str(), f.field.c_str(), f.order, f.order_max, f.points, fmt_e(f.finest_l2).c_str(),
                  f.wall_seconds);
    o << line;
  }
  int failed = 0;
  for (const auto& r : report.rows) failed += r.field.rfind("run failed", 0) == 0 ? 1 : 0;
  std::snprintf(line, sizeof line, "%zu runs' rows, %d failed runs, %.1f s\n", report.rows.size(), failed,
                report.wall_seconds);
  o << line;
  return o.str();
}

std::string format_table(const Report& report) {
  // Columns as wide as their widest entry, so that long case and field names stay aligned.
  std::size_t wc = 4, wf = 5, ws = 4;
  for (const auto& r : report.rows) {
    wc = std::max(wc, r.case_name.size());
    wf = std::max(wf, r.field.size());
    ws = std::max(ws, r.size.size());
  }
  auto pad = [](const std::string& t, std::size_t w) { return t + std::string(w > t.size() ? w - t.size() : 0, ' '); };
  std::ostringstream o;
  char line[256];
  o << pad("case", wc) << ' ' << pad("field", wf) << ' ' << pad("size", ws) << ' ';
  std::snprintf(line, sizeof line, "%-10s %-10s %-17s %-10s %-6s %8s %10s\n", "L2 rel", "max rel",
                "tolerance", "bound", "result", "wall s", "particles");
  o << line;
  int failed = 0;
  for (const auto& r : report.rows) {
    const std::string tol = std::string(r.checked == Norm::l2 ? "L2" : "max") + " <= " + fmt_e(r.tolerance);
    o << pad(r.case_name, wc) << ' ' << pad(r.field, wf) << ' ' << pad(r.size, ws) << ' ';
    std::snprintf(line, sizeof line, "%-10s %-10s %-17s %-10s %-6s %8.2f %10zu\n", fmt_e(r.l2).c_str(),
                  fmt_e(r.max).c_str(), tol.c_str(), bound_name(r.bound), r.pass ? "pass" : "FAIL",
                  r.wall_seconds, r.particles);
    o << line;
    failed += r.pass ? 0 : 1;
  }
  std::snprintf(line, sizeof line, "%zu rows, %d failed, %.1f s\n", report.rows.size(), failed,
                report.wall_seconds);
  o << line;
  return o.str();
}

std::string format_csv(const Report& report) {
  std::ostringstream o;
  o << "case,field,size,l2_rel,max_rel,norm,tolerance,bound,pass,wall_s,particles\n";
  o.precision(6);
  for (const auto& r : report.rows) {
    o << r.case_name << ",\"" << r.field << "\",\"" << r.size << "\"," << r.l2 << "," << r.max << ","
      << (r.checked == Norm::l2 ? "L2" : "max") << "," << r.tolerance << "," << bound_name(r.bound)
      << "," << (r.pass ? 1 : 0) << ","
      << r.wall_seconds << "," << r.particles << "\n";
  }
  return o.str();
}

}  // namespace htmsph::validate
