#pragma once
// `htmsph validate`: the analytic validation cases run in-process, each compared with its
// reference (engine/validate/references.hpp), and the error table. The cases' scenes are
// data: scenarios/validation/*.toml (and scenarios/kirsch_hole.toml), compiled into the
// library, sized by --set overrides (the quick and the full size of each case).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/sim/simulation.hpp"

namespace htmsph::validate {

/// Options that cannot be used: an unknown case name (exit code 2).
class ValidateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Which norm a row's tolerance applies to.
enum class Norm { l2, max };

/// One compared quantity of a case: its errors against the reference, both relative (L2:
/// sqrt(sum e^2 / sum ref^2) over the compared particles; max: max |e| over the case's scale,
/// named in docs/VALIDATION.md), the tolerance on one of them, and the case's cost.
struct Row {
  std::string case_name;
  std::string field;        // e.g. "T", "p", "hoop stress, wall row"
  std::string size;         // the resolution it ran at, e.g. "dx = L/25"
  double l2 = 0;            // relative L2 error
  double max = 0;           // relative max error
  Norm checked = Norm::l2;  // the norm held to `tolerance`
  double tolerance = 0;
  bool pass = false;
  double wall_seconds = 0;    // the whole case (all its runs)
  std::size_t particles = 0;  // of the case's main run
};

/// What each case is, for the listing and the error of an unknown name.
struct CaseInfo {
  std::string name;
  std::string summary;     // what is compared with what
  std::string quick_size;  // the --quick resolution
  std::string full_size;
};

/// The known cases, in the order they run.
const std::vector<CaseInfo>& cases();

struct Options {
  bool quick = false;
  std::vector<std::string> only;   // case names; empty: every case
  int threads = 0;                 // 0: all cores
  double tolerance_factor = 1;     // every row's tolerance times this
  std::filesystem::path work_dir;  // the runs' result files (removed after); empty: a temporary one
  std::ostream* log = nullptr;     // one line per case as it runs
};

struct Report {
  std::vector<Row> rows;
  double wall_seconds = 0;
  [[nodiscard]] bool passed() const;
};

/// Check the case names (ValidateError naming the unknown one and listing the known ones),
/// then run the cases and compare them with their references.
Report run_validation(const Options& options);

/// The error table, one line per row, and a last line with the count of failures.
std::string format_table(const Report& report);

/// The rows as CSV (header: case,field,size,l2_rel,max_rel,norm,tolerance,pass,wall_s,particles).
std::string format_csv(const Report& report);

/// The text of an embedded validation scene ("conduction_erfc", "kirsch_hole", ...); empty
/// when there is none of that name (engine/validate/scenes.cmake generates the table).
std::string_view embedded_scene(std::string_view name);

// ---------------------------------------------------------------- for the cases

/// What a case is given: its size, and runs of its scenes.
class CaseContext {
 public:
  CaseContext(const Options& options, std::filesystem::path dir, std::string name);
  [[nodiscard]] bool quick() const { return quick_; }
  /// Load the embedded scene `scene` with `overrides` and run it into its own directory.
  std::unique_ptr<Simulation> run(const std::string& scene, const std::vector<std::string>& overrides,
                                  RunSummary* summary = nullptr);
  /// The particles of the case's main run (the largest so far).
  [[nodiscard]] std::size_t particles() const { return particles_; }

 private:
  bool quick_ = false;
  int threads_ = 0;
  std::filesystem::path dir_;
  std::string name_;
  int runs_ = 0;
  std::size_t particles_ = 0;
};

/// A row from accumulated errors: pass when the checked norm is within the tolerance.
/// max_scale 0: the max error relative to each point's own reference value.
struct ErrorSum {
  double e2 = 0, r2 = 0, emax = 0, emax_local = 0;
  void add(double computed, double ref) {
    const double e = computed - ref;
    e2 += e * e;
    r2 += ref * ref;
    emax = std::max(emax, std::abs(e));
    emax_local = std::max(emax_local, ref != 0 ? std::abs(e) / std::abs(ref) : INFINITY);
  }
};
Row make_row(const std::string& field, const std::string& size, const ErrorSum& s, double max_scale,
             Norm checked, double tolerance);

using CaseFunction = std::function<std::vector<Row>(CaseContext&)>;
/// The case functions by name (engine/validate/cases.cpp), in the order of cases().
const std::vector<std::pair<CaseInfo, CaseFunction>>& case_table();

}  // namespace htmsph::validate
