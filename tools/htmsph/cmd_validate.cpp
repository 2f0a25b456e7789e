#include "tools/htmsph/cmd_validate.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <system_error>

#include "engine/validate/validate.hpp"

namespace htmsph::cli {

namespace {

bool write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p);
  if (!(f << text)) {
    std::cerr << "htmsph validate: cannot write " << p.string() << "\n";
    return false;
  }
  return true;
}

/// The --out directory of a study, created; empty (after the message) when it cannot be.
std::filesystem::path out_dir(const Args& args, const char* fallback) {
  const std::filesystem::path dir = args.out ? std::filesystem::path(*args.out) : fallback;
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec)) {
    std::cerr << "htmsph validate: --out: '" << dir.string()
              << "' is a file; allowed: a directory (created when missing)\n";
    return {};
  }
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir, ec)) {
    std::cerr << "htmsph validate: --out: cannot create the directory '" << dir.string() << "' ("
              << ec.message() << "); allowed: a writable directory path\n";
    return {};
  }
  return dir;
}

int stability(const Args& args) {
  const std::filesystem::path dir = out_dir(args, "out/stability");
  if (dir.empty()) return 2;
  validate::StabilityOptions opt;
  opt.threads = args.threads;
  opt.log = args.quiet ? nullptr : &std::cerr;
  validate::StabilityReport report;
  try {
    report = validate::run_stability(opt, args.cases);
  } catch (const validate::ValidateError& e) {
    std::cerr << "htmsph validate: " << e.what() << "\n";
    return 2;
  }
  std::cout << validate::format_stability_table(report);
  if (!write_file(dir / "stability.csv", validate::format_stability_csv(report))) return 1;
  std::cout << "wrote " << (dir / "stability.csv").string()
            << "; chart: python3 tools/plot_convergence.py " << dir.string() << " --stability\n";
  return 0;
}

int convergence(const Args& args) {
  const std::filesystem::path dir = out_dir(args, "out/convergence");
  if (dir.empty()) return 2;
  validate::ConvergenceOptions opt;
  opt.only = args.cases;
  opt.threads = args.threads;
  opt.quick = args.quick;
  opt.log = args.quiet ? nullptr : &std::cerr;
  validate::ConvergenceReport report;
  try {
    report = validate::run_convergence(opt);
  } catch (const validate::ValidateError& e) {
    std::cerr << "htmsph validate: " << e.what() << "\n";
    return 2;
  }
  std::cout << validate::format_orders_table(report);
  if (!write_file(dir / "convergence.csv", validate::format_convergence_csv(report)) ||
      !write_file(dir / "orders.csv", validate::format_orders_csv(report))) {
    return 1;
  }
  std::cout << "wrote " << (dir / "convergence.csv").string() << " and " << (dir / "orders.csv").string()
            << "; charts: python3 tools/plot_convergence.py " << dir.string() << "\n";
  for (const auto& r : report.rows) {
    if (r.field.rfind("run failed", 0) == 0) return 1;
  }
  return 0;
}

}  // namespace

int cmd_validate(const Args& args) {
  if (args.convergence) return convergence(args);
  if (args.stability) return stability(args);
  validate::Options opt;
  opt.quick = args.quick;
  opt.only = args.cases;
  opt.threads = args.threads;
  opt.tolerance_factor = args.tolerance_factor;
  opt.log = args.quiet ? nullptr : &std::cerr;
  validate::Report report;
  try {
    report = validate::run_validation(opt);
  } catch (const validate::ValidateError& e) {
    std::cerr << "htmsph validate: " << e.what() << "\n";
    return 2;
  }
  std::cout << validate::format_table(report);
  if (args.csv && !write_file(*args.csv, validate::format_csv(report))) return 1;
  return report.passed() ? 0 : 1;
}

}  // namespace htmsph::cli
