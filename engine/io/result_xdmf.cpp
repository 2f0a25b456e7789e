// run.xdmf (XDMF 3) for ParaView: one Temporal collection of Uniform grids, one a frame,
// naming the datasets of run.h5 (docs/ARCHITECTURE.md, "Writing the result file"). Only
// whole datasets are named (Xdmf3, ParaView's default reader, reads no hyperslabs): the
// components and vectors of multi-column fields are the virtual datasets of /views.
#include <cerrno>
#include <cstring>
#include <string_view>
#include <system_error>

#include "engine/io/result_writer_impl.hpp"

namespace htmsph {
namespace fs = std::filesystem;

namespace {

constexpr std::string_view xdmf_footer = "    </Grid>\n  </Domain>\n</Xdmf>\n";

std::string xdmf_data_item(const std::string& path, const std::string& dims,
                           const char* number_type, int precision) {
  return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + number_type + "\" Precision=\"" +
         std::to_string(precision) + "\" Format=\"HDF\">run.h5:" + path + "</DataItem>";
}

}  // namespace

const char* const ResultWriter::Impl::xdmf_header =
    "<?xml version=\"1.0\" ?>\n"
    "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    "<Xdmf Version=\"3.0\">\n"
    "  <Domain>\n"
    "    <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";

std::string ResultWriter::Impl::xdmf_grid(const std::string& name, double time,
                                          const std::vector<FieldShape>& fields) const {
  const std::string ns = std::to_string(n);
  const std::string frame = "/frames/" + name + "/";
  const std::string views = "/views/" + name + "/";
  bool deformed = false;
  for (const FieldShape& f : fields) deformed = deformed || (f.name == "x" && f.columns == 2);
  std::string x;
  x += "      <Grid Name=\"" + name + "\" GridType=\"Uniform\">\n";
  x += "        <Time Value=\"" + result_names::number(time) + "\"/>\n";
  x += "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + ns +
       "\" NodesPerElement=\"1\">\n          " +
       xdmf_data_item("/particles/vertex", ns, "UInt", 4) + "\n        </Topology>\n";
  x += "        <Geometry GeometryType=\"XY\">\n          " +
       xdmf_data_item(deformed ? frame + "x" : "/particles/X", ns + " 2", "Float", 8) +
       "\n        </Geometry>\n";
  auto attribute = [&](const std::string& attr, const char* type, const std::string& item) {
    x += "        <Attribute Name=\"" + attr + "\" AttributeType=\"" + type +
         "\" Center=\"Node\">\n";
    x += "          " + item + "\n        </Attribute>\n";
  };
  attribute("group", "Scalar", xdmf_data_item("/particles/group", ns, "UInt", 8));
  attribute("material", "Scalar", xdmf_data_item("/particles/material", ns, "UInt", 2));
  attribute("volume", "Scalar", xdmf_data_item("/particles/volume", ns, "Float", 8));
  for (const std::string& region : region_masks) {
    attribute("region_" + region, "Scalar",
              xdmf_data_item("/particles/regions/" + region, ns, "UChar", 1));
  }
  for (const FieldShape& f : fields) {
    if (f.columns == 1) {
      attribute(f.name, "Scalar", xdmf_data_item(frame + f.name, ns, "Float", 8));
      continue;
    }
    if (f.name == "x") continue;  // the geometry
    if (f.columns == 2) {
      attribute(f.name, "Vector", xdmf_data_item(views + f.name, ns + " 3", "Float", 8));
    }
    for (const std::string& part : result_names::component_names(f.name, f.columns)) {
      const std::string view = f.name + "_" + part;
      attribute(view, "Scalar", xdmf_data_item(views + view, ns, "Float", 8));
    }
  }
  x += "      </Grid>\n";
  return x;
}

void ResultWriter::Impl::write_xdmf() const {
  fs::path tmp = xdmf_path;
  tmp += ".tmp";
  CFile out(std::fopen(tmp.c_str(), "wb"));
  if (!out) {
    throw ResultFileError(tmp.string() + ": cannot create the XDMF file: " + std::strerror(errno));
  }
  bool written =
      std::fwrite(xdmf_text.data(), 1, xdmf_text.size(), out.get()) == xdmf_text.size() &&
      std::fwrite(xdmf_footer.data(), 1, xdmf_footer.size(), out.get()) == xdmf_footer.size();
  int err = written ? 0 : errno;
  if (std::fclose(out.release()) != 0 && written) {
    written = false;
    err = errno;
  }
  std::error_code ec;
  if (!written) {
    fs::remove(tmp, ec);  // the previous run.xdmf stays
    throw ResultFileError(tmp.string() + ": cannot write the XDMF file: " + std::strerror(err));
  }
  fs::rename(tmp, xdmf_path, ec);
  if (ec) throw ResultFileError(xdmf_path.string() + ": cannot replace: " + ec.message());
}

}  // namespace htmsph
