"""What the scripts in tools/ share: opening a result file, its text attributes, a report."""
import sys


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
