#pragma once
// Names and units of the quantities a user reads, in one place: a quantity has one name in
// the result file's frames and views, run.xdmf, the monitor CSVs and tables, sweep summaries
// and the plotting tools (docs/SCENE_FORMAT.md, "[[monitor]]").
#include <string>

namespace htmsph {

/// The SI unit of a frame field (m, m/s, Pa, degC; "" for D and active).
std::string frame_field_units(const std::string& field);

/// A monitor quantity's name for one of the short names scenes may still use (ux, uy, vx, vy,
/// sxx, syy, sxy, szz, s1, s2); any other name as it is.
std::string canonical_quantity(const std::string& name);
/// The same for a monitor column ("syy[3]" -> "sigma_yy[3]").
std::string canonical_column(const std::string& column);
/// The SI unit of a monitor quantity or column (m, m/s, Pa, degC; "" for D).
std::string quantity_units(const std::string& quantity);

}  // namespace htmsph
