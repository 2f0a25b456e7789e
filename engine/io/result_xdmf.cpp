// run.xdmf (XDMF 3) for ParaView: one Temporal collection of Uniform grids, one a frame,
// naming the datasets of run.h5 (docs/ARCHITECTURE.md, "Writing the result file").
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
  std::string x;
  x += "      <Grid Name=\"" + name + "\" GridType=\"Uniform\">\n";
  x += "        <Time Value=\"" + result_names::number(time) + "\"/>\n";
  x += "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + ns +
       "\" NodesPerElement=\"1\"/>\n";
  x += "        <Geometry GeometryType=\"XY\">\n          " +
       xdmf_data_item("/particles/X", ns + " 2", "Float", 8) + "\n        </Geometry>\n";
  auto scalar = [&](const std::string& attr, const std::string& item) {
    x += "        <Attribute Name=\"" + attr + "\" AttributeType=\"Scalar\" Center=\"Node\">\n";
    x += "          " + item + "\n        </Attribute>\n";
  };
  scalar("group", xdmf_data_item("/particles/group", ns, "Int", 8));
  scalar("material", xdmf_data_item("/particles/material", ns, "UInt", 2));
  scalar("volume", xdmf_data_item("/particles/volume", ns, "Float", 8));
  for (const FieldShape& f : fields) {
    const std::string path = "/frames/" + name + "/" + f.name;
    if (f.columns == 1) {
      scalar(f.name, xdmf_data_item(path, ns, "Float", 8));
      continue;
    }
    const std::string cs = std::to_string(f.columns);
    const std::vector<std::string> parts = result_names::component_names(f.name, f.columns);
    for (std::size_t c = 0; c < f.columns; ++c) {
      const std::string slab =
          "<DataItem ItemType=\"HyperSlab\" Type=\"HyperSlab\" Dimensions=\"" + ns +
          " 1\">\n            <DataItem Dimensions=\"3 2\" NumberType=\"Int\" Format=\"XML\">0 " +
          std::to_string(c) + " 1 1 " + ns + " 1</DataItem>\n            " +
          xdmf_data_item(path, ns + " " + cs, "Float", 8) + "\n          </DataItem>";
      scalar(f.name + "_" + parts[c], slab);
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
