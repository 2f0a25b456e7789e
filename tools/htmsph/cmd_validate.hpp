#pragma once
// htmsph validate: the analytic validation cases and their error table
// (engine/validate/validate.hpp).
#include "tools/htmsph/cli_args.hpp"

namespace htmsph::cli {

/// Run the cases the arguments name and print the table. Returns the exit code: 0 every
/// row within its tolerance, 1 a row failed (or the CSV cannot be written), 2 an unknown
/// case name (the message lists the known ones).
int cmd_validate(const Args& args);

}  // namespace htmsph::cli
