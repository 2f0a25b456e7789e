"""What the scripts in tools/ share: opening a result file, its text attributes, monitor
tables and CSVs by their quantities' names, units for plots, a report."""
import csv
import sys

# The short monitor names of result files written before monitors were named as the frames'
# components (u_x, sigma_yy, ...): read under the names of now.
QUANTITY_ALIASES = {"ux": "u_x", "uy": "u_y", "vx": "v_x", "vy": "v_y", "sxx": "sigma_xx",
                    "syy": "sigma_yy", "sxy": "sigma_xy", "szz": "sigma_zz", "s1": "sigma_1",
                    "s2": "sigma_2"}

# The units plots use, from the SI units of the files: (scale, label) by SI unit. Stresses
# and pressures in MPa (tension positive, as in the files), displacements in mm.
PLOT_UNITS = {"Pa": (1e-6, "MPa"), "m": (1e3, "mm"), "m/s": (1.0, "m/s"), "degC": (1.0, "degC"),
              "s": (1.0, "s"), "": (1.0, "")}


def quantity_units(name):
    """The SI unit of a monitor column by its quantity ("" for D, the step)."""
    base = canonical_column(name).partition("[")[0]
    if base == "time":
        return "s"
    if base in ("u_x", "u_y"):
        return "m"
    if base in ("v_x", "v_y"):
        return "m/s"
    if base.startswith("sigma_") or base in ("tau_max", "p"):
        return "Pa"
    return "degC" if base == "T" else ""


def canonical_column(name):
    """A monitor column's name of now ("syy[3]" -> "sigma_yy[3]")."""
    base, bracket, rest = name.partition("[")
    return QUANTITY_ALIASES.get(base, base) + bracket + rest


def split_header_cell(cell):
    """("u_y", "m") for the CSV header cell "u_y [m]"; (cell, "") without a unit."""
    if cell.endswith("]") and " [" in cell:
        name, _, unit = cell[:-1].rpartition(" [")
        return name, unit
    return cell, ""


def read_csv_table(path):
    """A CSV with a header line (a monitor CSV, sweep.csv): (names, units, rows), the header's
    cells split into names and units, each row a dict by name (text values)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty file (expected a header line)")
    cells = [split_header_cell(c) for c in rows[0]]
    names = [canonical_column(n) for n, _ in cells]
    units = [u for _, u in cells]
    return names, units, [dict(zip(names, r)) for r in rows[1:]]


def monitor_table(f, name):
    """{column: values} of the result file's /monitors/<name> (time, step, then its columns
    by the names of now), and {column: SI unit} where the file records them."""
    d = f["monitors"][name]
    cols = [canonical_column(c) for c in text_attr(d, "columns").split(",")]
    units = text_attr(d, "units").split(",") if "units" in d.attrs else []
    if len(units) != len(cols):  # a file older than the units attribute
        units = [quantity_units(c) for c in cols]
    data = d[...]
    return {c: data[:, i] for i, c in enumerate(cols)}, dict(zip(cols, units))


def open_result(path, tool):
    """The result file at path, read-only; exits naming the tool when it cannot be opened."""
    import h5py  # here: the report-only scripts run without h5py

    try:
        return h5py.File(path, "r")
    except OSError as e:
        sys.exit(f"{tool}: cannot open {path}: {e}")


def text_attr(obj, name):
    """A string attribute of an HDF5 object ("" when absent)."""
    v = obj.attrs.get(name, "")
    return v.decode() if isinstance(v, bytes) else str(v)


def emit_report(text, path):
    """Print a report, and write it to path too unless path is empty."""
    print(text)
    if path:
        with open(path, "w") as out:
            out.write(text)
