#include "vibrobed/archive/xdmf.hpp"

#include <filesystem>
#include <fstream>

namespace vibrobed::archive {
namespace {

// One row [case, frame, :] of a [cases, frames, particles] dataset.
std::string Slab(const std::string& file, const Layout& l, int frame, const char* dataset) {
  const auto n = std::to_string(l.sub_particles);
  return "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" + n +
         "\" Type=\"HyperSlab\">\n"
         "  <DataItem Dimensions=\"3 3\" Format=\"XML\">0 " +
         std::to_string(frame) + " 0  1 1 1  1 1 " + n +
         "</DataItem>\n"
         "  <DataItem Dimensions=\"" +
         std::to_string(l.cases) + " " + std::to_string(l.snapshot_frames) + " " + n +
         "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" + file + ":/cases/" + dataset +
         "</DataItem>\n"
         "</DataItem>\n";
}

}  // namespace

std::string WriteXdmf(const std::string& archive_path, const Layout& layout, const CaseResult& result) {
  const std::filesystem::path h5(archive_path);
  std::filesystem::path xdmf = h5;
  xdmf.replace_extension(".xdmf");
  const std::string file = h5.filename().string();  // relative: the two files travel together
  const std::string n = std::to_string(layout.sub_particles);
  std::ofstream out(xdmf);
  out << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n<Domain>\n"
      << "<Grid Name=\"snapshots\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (int f = 0; f < layout.snapshot_frames && f < static_cast<int>(result.snapshots.size()); ++f) {
    out << "<Grid Name=\"frame" << f << "\" GridType=\"Uniform\">\n"
        << "<Time Value=\"" << result.snapshots[static_cast<std::size_t>(f)].time << "\"/>\n"
        << "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
        << "<Geometry GeometryType=\"XY\">\n<DataItem ItemType=\"Function\" Function=\"JOIN($0, $1)\" Dimensions=\""
        << n << " 2\">\n"
        << Slab(file, layout, f, "snapshot_x") << Slab(file, layout, f, "snapshot_z") << "</DataItem>\n</Geometry>\n";
    for (const char* v : {"snapshot_vx", "snapshot_vz"}) {
      out << "<Attribute Name=\"" << (v + 9) << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
          << Slab(file, layout, f, v) << "</Attribute>\n";
    }
    out << "</Grid>\n";
  }
  out << "</Grid>\n</Domain>\n</Xdmf>\n";
  return xdmf.string();
}

}  // namespace vibrobed::archive
