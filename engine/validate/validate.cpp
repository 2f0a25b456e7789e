#include "engine/validate/validate.hpp"

#include <unistd.h>

#include <chrono>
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

CaseContext::CaseContext(const Options& options, std::filesystem::path dir, std::string name)
    : quick_(options.quick), threads_(options.threads), dir_(std::move(dir)), name_(std::move(name)) {}

std::unique_ptr<Simulation> CaseContext::run(const std::string& scene,
                                             const std::vector<std::string>& overrides,
                                             RunSummary* summary) {
  const std::string_view text = embedded_scene(scene);
  if (text.empty()) throw std::logic_error("validate: no embedded scene '" + scene + "'");
  const std::string file = scene == "kirsch_hole" ? "scenarios/kirsch_hole.toml"
                                                  : "scenarios/validation/" + scene + ".toml";
  auto sim = std::make_unique<Simulation>(parse_scene(text, file, overrides));
  RunOptions o;
  o.out_dir = dir_ / (name_ + "_" + std::to_string(runs_++) + "_" + scene);
  o.threads = threads_;
  const RunSummary s = sim->run(o);
  std::filesystem::remove_all(o.out_dir);
  if (summary) *summary = s;
  particles_ = std::max(particles_, sim->state().particles.n);
  return sim;
}

Row make_row(const std::string& field, const std::string& size, const ErrorSum& s, double max_scale,
             Norm checked, double tolerance) {
  Row r;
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

Report run_validation(const Options& options) {
  for (const auto& name : options.only) {
    bool known = false;
    for (const auto& c : cases()) known = known || c.name == name;
    if (!known) {
      throw ValidateError("--case: found '" + name + "'; allowed: " + known_names());
    }
  }
  const auto t_all = std::chrono::steady_clock::now();
  std::filesystem::path dir = options.work_dir;
  const bool own_dir = dir.empty();
  if (own_dir) {
    dir = std::filesystem::temp_directory_path() /
          ("htmsph_validate_" + std::to_string(::getpid()));
  }
  std::filesystem::create_directories(dir);
  Report report;
  for (const auto& [info, fn] : case_table()) {
    if (!options.only.empty() &&
        std::find(options.only.begin(), options.only.end(), info.name) == options.only.end()) {
      continue;
    }
    if (options.log) {
      *options.log << "validate: " << info.name << " (" << (options.quick ? info.quick_size : info.full_size)
                   << ") ..." << std::endl;
    }
    const auto t0 = std::chrono::steady_clock::now();
    CaseContext ctx(options, dir, info.name);
    std::vector<Row> rows = fn(ctx);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (auto& r : rows) {
      if (options.tolerance_factor != 1) {
        r.tolerance *= options.tolerance_factor;
        const double v = r.checked == Norm::l2 ? r.l2 : r.max;
        r.pass = std::isfinite(v) && v <= r.tolerance;
      }
      r.case_name = info.name;
      r.wall_seconds = wall;
      r.particles = ctx.particles();
      report.rows.push_back(std::move(r));
    }
  }
  if (own_dir) std::filesystem::remove_all(dir);
  report.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();
  return report;
}

std::string format_table(const Report& report) {
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%-17s %-30s %-12s %-10s %-10s %-17s %-6s %8s %10s\n", "case", "field",
                "size", "L2 rel", "max rel", "tolerance", "result", "wall s", "particles");
  o << line;
  int failed = 0;
  for (const auto& r : report.rows) {
    const std::string tol = std::string(r.checked == Norm::l2 ? "L2" : "max") + " <= " + fmt_e(r.tolerance);
    std::snprintf(line, sizeof line, "%-17s %-30s %-12s %-10s %-10s %-17s %-6s %8.2f %10zu\n",
                  r.case_name.c_str(), r.field.c_str(), r.size.c_str(), fmt_e(r.l2).c_str(),
                  fmt_e(r.max).c_str(), tol.c_str(), r.pass ? "pass" : "FAIL", r.wall_seconds, r.particles);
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
  o << "case,field,size,l2_rel,max_rel,norm,tolerance,pass,wall_s,particles\n";
  o.precision(6);
  for (const auto& r : report.rows) {
    o << r.case_name << ",\"" << r.field << "\",\"" << r.size << "\"," << r.l2 << "," << r.max << ","
      << (r.checked == Norm::l2 ? "L2" : "max") << "," << r.tolerance << "," << (r.pass ? 1 : 0) << ","
      << r.wall_seconds << "," << r.particles << "\n";
  }
  return o.str();
}

}  // namespace htmsph::validate
