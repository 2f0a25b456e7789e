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

/// What a row's tolerance is: a physics target (the accuracy the method is to reach there,
/// whatever it measures today: an exact identity, a spacing, a few percent that a user
/// needs) or a regression bound (set a little above the error measured today, so that a
/// change that makes it worse fails).
enum class Bound { target, regression };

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
  Bound bound = Bound::regression;
  bool pass = false;
  double wall_seconds = 0;    // the whole case (all its runs)
  std::size_t particles = 0;  // of the case's main run
  double dx = 0;              // the spacing of the case's main run (m)
  std::string method = "default";  // the method choice it ran with (--convergence)
};

/// A method choice of the convergence study: its name and the scene overrides (--set
/// syntax) it adds to every run of a case, given the run's spacing dx (m).
struct Method {
  std::string name;
  std::function<std::vector<std::string>(double dx)> overrides;
};

/// What each case is, for the listing and the error of an unknown name.
struct CaseInfo {
  std::string name;
  std::string summary;     // what is compared with what
  std::string quick_size;  // the --quick resolution
  std::string full_size;
  double length = 1;            // the case's length L: the spacing is L / n
  int quick_n = 0, full_n = 0;  // n of the quick and the full size
  std::vector<int> levels;      // n of the convergence study, coarse to fine
  std::vector<Method> methods;  // its method choices besides "default" (the scene as it is)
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

/// The convergence study (--convergence): every chosen case at each of its levels, with the
/// default method and each of its method choices.
struct ConvergenceOptions {
  std::vector<std::string> only;   // case names; empty: every case
  int threads = 0;
  bool quick = false;              // only the two coarsest levels and the default method
  std::filesystem::path work_dir;  // as Options::work_dir
  std::ostream* log = nullptr;
};

/// A fitted convergence order: error ~ C dx^order by least squares in log-log over the
/// levels with a finite, positive error.
struct OrderFit {
  std::string case_name, method, field;
  double order = NAN;     // slope of log(error) against log(dx), L2 norm
  double order_max = NAN; // the same for the max norm
  int points = 0;         // levels used by the L2 fit
  double finest_l2 = NAN; // the L2 error at the finest level
  double wall_seconds = 0;  // all levels together
};

struct ConvergenceReport {
  std::vector<Row> rows;   // one per case, method, level and field
  std::vector<OrderFit> fits;
  double wall_seconds = 0;
};

/// Slope of the least-squares line log(e) = a + order log(dx) over the points with finite
/// e > 0 and dx > 0 (NAN with fewer than two distinct dx); `used` the points taken.
double fit_order(const std::vector<double>& dx, const std::vector<double>& error, int* used = nullptr);

/// Check the case names (ValidateError), then run the study.
ConvergenceReport run_convergence(const ConvergenceOptions& options);

/// The study's rows as CSV: case,method,dx,particles,field,l2,max,wall_s.
std::string format_convergence_csv(const ConvergenceReport& report);
/// The fitted orders as CSV: case,method,field,order_l2,order_max,points,finest_l2,wall_s.
std::string format_orders_csv(const ConvergenceReport& report);
/// The fitted orders as a table.
std::string format_orders_table(const ConvergenceReport& report);

/// The stability map of the explicit integrators (--stability, docs/VALIDATION.md): for each
/// method choice, the largest step factor f (the step over the engine's predicted limit) at
/// which a noise-excited block stays bounded for its 1000 steps, found by bisection:
/// mechanics_explicit (scenarios/validation/stability_block.toml, dx / c_p), heat_explicit
/// (stability_heat.toml, dx^2 / (4 a)) and seepage_explicit (stability_seepage.toml, dx^2 /
/// (4 D_h), with conductivity and storage contrasts across a band).
struct StabilityOptions {
  int threads = 0;
  int iterations = 8;              // bisection steps once a stable and an unstable f are found
  std::filesystem::path work_dir;  // as Options::work_dir
  std::ostream* log = nullptr;
};

struct StabilityRow {
  std::string case_name = "mechanics_explicit";
  std::string method;
  double predicted_dt = 0;        // the engine's limit dx / c_p (s)
  double largest_stable_dt = 0;   // f * predicted_dt (s)
  double ratio = NAN;             // f: the largest stable factor found (16: stable up to 16;
                                  // 0: unstable even at 1/256)
  std::string fails_by;           // how the first unstable run above it ended
  double wall_seconds = 0;
};

struct StabilityReport {
  std::vector<StabilityRow> rows;
  double wall_seconds = 0;
};

/// A method choice of the stability map: its case, name and the overrides of its scene.
struct StabilityMethod {
  std::string case_name;  // mechanics_explicit, heat_explicit, seepage_explicit
  std::string method;     // unique over all cases
  std::vector<std::string> overrides;
};
const std::vector<StabilityMethod>& stability_methods();

/// Run the map; `only` names methods or whole cases of stability_methods() (ValidateError
/// when unknown).
StabilityReport run_stability(const StabilityOptions& options, const std::vector<std::string>& only = {});

/// CSV: case,method,predicted_dt,largest_stable_dt,ratio,fails_by,wall_s.
std::string format_stability_csv(const StabilityReport& report);
std::string format_stability_table(const StabilityReport& report);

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

/// The rows as CSV (header: case,field,size,l2_rel,max_rel,norm,tolerance,bound,pass,wall_s,
/// particles; bound: target or regression).
std::string format_csv(const Report& report);

/// The text of an embedded validation scene ("conduction_erfc", "kirsch_hole", ...); empty
/// when there is none of that name (engine/validate/scenes.cmake generates the table).
std::string_view embedded_scene(std::string_view name);

// ---------------------------------------------------------------- for the cases

/// What a case is given: its size, and runs of its scenes.
class CaseContext {
 public:
  /// `n`: the resolution (spacing L / n); `method`: overrides added to every run (null: none).
  CaseContext(bool quick, int threads, std::filesystem::path dir, const CaseInfo& info, int n,
              const Method* method = nullptr);
  [[nodiscard]] bool quick() const { return quick_; }
  /// The resolution n and the spacing L / n of this run of the case.
  [[nodiscard]] int n() const { return n_; }
  [[nodiscard]] double spacing() const { return length_ / n_; }
  /// Load the embedded scene `scene` with `overrides` and the method's overrides after them;
  /// without `with_method` (a calibration run of the case: an equivalent radius) only the
  /// method's discretisation keys, not its time integration ([heat] / [seepage] method and
  /// dt, the stages' keys).
  std::unique_ptr<Simulation> load(const std::string& scene, const std::vector<std::string>& overrides,
                                   bool with_method = true);
  /// Run a loaded simulation into its own directory (removed after); `after_step` is called
  /// after every step (to sample the state as a monitor would).
  RunSummary run(Simulation& sim, const std::function<void()>& after_step = nullptr);
  /// load, then run.
  std::unique_ptr<Simulation> run(const std::string& scene, const std::vector<std::string>& overrides,
                                  RunSummary* summary = nullptr, bool with_method = true);
  /// The particles of the case's main run (the largest so far).
  [[nodiscard]] std::size_t particles() const { return particles_; }

 private:
  bool quick_ = false;
  int threads_ = 0;
  std::filesystem::path dir_;
  std::string name_;
  double length_ = 1;
  int n_ = 1;
  const Method* method_ = nullptr;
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
             Norm checked, double tolerance, Bound bound);

using CaseFunction = std::function<std::vector<Row>(CaseContext&)>;
/// The case functions by name (engine/validate/cases.cpp), in the order of cases().
const std::vector<std::pair<CaseInfo, CaseFunction>>& case_table();

}  // namespace htmsph::validate
