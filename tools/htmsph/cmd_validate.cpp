#include "tools/htmsph/cmd_validate.hpp"

#include <fstream>
#include <iostream>

#include "engine/validate/validate.hpp"

namespace htmsph::cli {

int cmd_validate(const Args& args) {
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
  if (args.csv) {
    std::ofstream f(*args.csv);
    if (!(f << validate::format_csv(report))) {
      std::cerr << "htmsph validate: cannot write " << *args.csv << "\n";
      return 1;
    }
  }
  return report.passed() ? 0 : 1;
}

}  // namespace htmsph::cli
