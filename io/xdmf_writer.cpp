#include "io/xdmf_writer.hpp"

#include <sstream>

#include "io/atomic_file.hpp"
#include "io/scene_schema.hpp"

namespace talus::io {

namespace {

// Row `frame` of a [frames, n, width] dataset, as an XDMF hyperslab.
void frame_slab(std::ostringstream& out, const XdmfInput& in, const std::string& dataset, std::size_t frame,
                int width) {
  const std::size_t frames = in.frame_times.size();
  const std::int64_t n = in.grain_count;
  out << "        <DataItem ItemType=\"HyperSlab\" Dimensions=\"" << n << " " << width << "\" Type=\"HyperSlab\">\n"
      << "          <DataItem Dimensions=\"3 3\" Format=\"XML\">" << frame << " 0 0 1 1 1 1 " << n << " " << width
      << "</DataItem>\n"
      << "          <DataItem Dimensions=\"" << frames << " " << n << " " << width
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << in.h5_name << ":/frames/" << dataset
      << "</DataItem>\n"
      << "        </DataItem>\n";
}

void grain_attribute(std::ostringstream& out, const XdmfInput& in, const std::string& name, const std::string& dataset,
                     const std::string& type) {
  out << "      <Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << "        <DataItem Dimensions=\"" << in.grain_count << "\" NumberType=\"" << type
      << "\" Precision=\"8\" Format=\"HDF\">" << in.h5_name << ":/grains/" << dataset << "</DataItem>\n"
      << "      </Attribute>\n";
}

// A wall surface as an inline (XML) triangle grid.
void wall_grid(std::ostringstream& out, const SurfaceMesh& m, const std::string& name, const double* time) {
  const std::size_t points = m.points.size() / 3, triangles = m.grain.size();
  out << "    <Grid Name=\"" << name << "\" GridType=\"Uniform\">\n";
  if (time) out << "      <Time Value=\"" << schema::format_number(*time) << "\"/>\n";
  out << "      <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << triangles << "\">\n"
      << "        <DataItem Dimensions=\"" << triangles << " 3\" NumberType=\"Int\" Precision=\"8\" Format=\"XML\">";
  for (const std::int64_t k : m.triangles) out << k << " ";
  out << "</DataItem>\n      </Topology>\n      <Geometry GeometryType=\"XYZ\">\n"
      << "        <DataItem Dimensions=\"" << points << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">";
  for (const double x : m.points) out << schema::format_number(x) << " ";
  out << "</DataItem>\n      </Geometry>\n"
      << "      <Attribute Name=\"wall\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      << "        <DataItem Dimensions=\"" << triangles << "\" NumberType=\"Int\" Precision=\"8\" Format=\"XML\">";
  for (const std::int64_t w : m.grain) out << w << " ";
  out << "</DataItem>\n      </Attribute>\n    </Grid>\n";
}

}  // namespace

std::string xdmf_text(const XdmfInput& in) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" ?>\n"
      << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      << "<Xdmf Version=\"3.0\">\n  <Domain>\n"
      << "  <Grid Name=\"grains\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t f = 0; f < in.frame_times.size(); ++f) {
    out << "    <Grid Name=\"frame_" << f << "\" GridType=\"Uniform\">\n"
        << "      <Time Value=\"" << schema::format_number(in.frame_times[f]) << "\"/>\n"
        << "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << in.grain_count << "\"/>\n"
        << "      <Geometry GeometryType=\"XYZ\">\n";
    frame_slab(out, in, "position", f, 3);
    out << "      </Geometry>\n";
    grain_attribute(out, in, "radius", "bounding_radius", "Float");
    grain_attribute(out, in, "id", "id", "Int");
    grain_attribute(out, in, "shape", "shape", "Int");
    grain_attribute(out, in, "material", "material", "Int");
    for (const std::string& field : in.fields) {
      if (field == "position" || field == kContactForcesField) continue;  // contacts: not in the XDMF
      const bool quaternion = field == "quaternion";
      out << "      <Attribute Name=\"" << field << "\" AttributeType=\"" << (quaternion ? "Matrix" : "Vector")
          << "\" Center=\"Node\">\n";
      frame_slab(out, in, field, f, quaternion ? 4 : 3);
      out << "      </Attribute>\n";
    }
    out << "    </Grid>\n";
  }
  out << "  </Grid>\n";
  if (!in.surfaces.empty()) {
    out << "  <Grid Name=\"surfaces\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const SurfaceFrameRecord& s : in.surfaces) {
      const std::string group = in.h5_name + ":/surfaces/frame_" + std::to_string(s.frame);
      out << "    <Grid Name=\"surface_" << s.frame << "\" GridType=\"Uniform\">\n"
          << "      <Time Value=\"" << schema::format_number(s.time) << "\"/>\n"
          << "      <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << s.triangle_count << "\">\n"
          << "        <DataItem Dimensions=\"" << s.triangle_count
          << " 3\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">" << group << "/triangles</DataItem>\n"
          << "      </Topology>\n"
          << "      <Geometry GeometryType=\"XYZ\">\n"
          << "        <DataItem Dimensions=\"" << s.point_count
          << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << group << "/points</DataItem>\n"
          << "      </Geometry>\n"
          << "      <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
          << "        <DataItem Dimensions=\"" << s.triangle_count
          << "\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">" << group << "/grain</DataItem>\n"
          << "      </Attribute>\n"
          << "    </Grid>\n";
    }
    out << "  </Grid>\n";
  }
  if (in.wall_surfaces.size() == 1) {
    wall_grid(out, in.wall_surfaces.front(), "walls", nullptr);
  } else if (!in.wall_surfaces.empty()) {
    out << "  <Grid Name=\"walls\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (std::size_t f = 0; f < in.wall_surfaces.size() && f < in.frame_times.size(); ++f)
      wall_grid(out, in.wall_surfaces[f], "walls_" + std::to_string(f), &in.frame_times[f]);
    out << "  </Grid>\n";
  }
  out << "  </Domain>\n</Xdmf>\n";
  return out.str();
}

void write_xdmf(const std::string& path, const XdmfInput& input) { write_text_atomically(path, xdmf_text(input)); }

}  // namespace talus::io
