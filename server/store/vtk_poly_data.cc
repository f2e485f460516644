#include "sabodem/server/store/vtk_poly_data.h"

#include <algorithm>
#include <cstring>
#include <sstream>

#ifdef SABODEM_HAVE_ZLIB
#include <zlib.h>
#endif

namespace sabodem::server {

namespace {

// x86-64 and every target Debian builds sabodem for are little-endian, as the files declare;
// the values go out as they sit in memory.
static_assert(sizeof(float) == 4);
template <class T>
std::string bytes_of(const std::vector<T>& v) {
  std::string out(v.size() * sizeof(T), '\0');
  if (!v.empty()) std::memcpy(out.data(), v.data(), out.size());
  return out;
}

void put_u64(std::string& out, std::uint64_t x) {
  char b[8];
  std::memcpy(b, &x, 8);
  out.append(b, 8);
}

// One array's block in the appended section: a UInt64 byte count then the bytes, or, compressed,
// the block table (count, block size, last block's size, each block's compressed size) then the
// compressed blocks.
// False when zlib failed (only for want of memory: compressBound's buffer is always big enough).
bool encode(const std::string& raw, bool compress, std::string& out) {
#ifdef SABODEM_HAVE_ZLIB
  if (compress) {
    constexpr std::size_t kBlock = 32768;
    const std::size_t nblocks = (raw.size() + kBlock - 1) / kBlock;
    std::vector<std::string> blocks;
    blocks.reserve(nblocks);
    for (std::size_t k = 0; k < nblocks; ++k) {
      const std::size_t len = std::min(kBlock, raw.size() - k * kBlock);
      uLongf cap = compressBound(static_cast<uLong>(len));
      std::string z(cap, '\0');
      if (compress2(reinterpret_cast<Bytef*>(z.data()), &cap,
                    reinterpret_cast<const Bytef*>(raw.data() + k * kBlock),
                    static_cast<uLong>(len), Z_DEFAULT_COMPRESSION) != Z_OK)
        return false;
      z.resize(cap);
      blocks.push_back(std::move(z));
    }
    put_u64(out, nblocks);
    put_u64(out, kBlock);
    put_u64(out, raw.size() % kBlock);  // the last block's size when partial, else 0 (as VTK)
    for (const std::string& z : blocks) put_u64(out, z.size());
    for (const std::string& z : blocks) out += z;
    return true;
  }
#else
  (void)compress;
#endif
  put_u64(out, raw.size());
  out += raw;
  return true;
}

}  // namespace

bool VtkPolyData::can_compress() {
#ifdef SABODEM_HAVE_ZLIB
  return true;
#else
  return false;
#endif
}

void VtkPolyData::point_floats(const std::string& name, const std::vector<float>& v,
                               int components) {
  point_data_.push_back({name, "Float32", components, bytes_of(v)});
}
void VtkPolyData::point_ints(const std::string& name, const std::vector<std::int32_t>& v) {
  point_data_.push_back({name, "Int32", 1, bytes_of(v)});
}
void VtkPolyData::point_uints(const std::string& name, const std::vector<std::uint32_t>& v) {
  point_data_.push_back({name, "UInt32", 1, bytes_of(v)});
}
void VtkPolyData::cell_floats(const std::string& name, const std::vector<float>& v,
                              int components) {
  cell_data_.push_back({name, "Float32", components, bytes_of(v)});
}
void VtkPolyData::cell_ints(const std::string& name, const std::vector<std::int32_t>& v) {
  cell_data_.push_back({name, "Int32", 1, bytes_of(v)});
}

std::string VtkPolyData::serialise(bool compress) const {
  compress = compress && can_compress();
  std::ostringstream xml;
  std::string appended;
  bool encoded = true;
  // every DataArray points at its block by its offset from the start of the appended bytes
  const auto array = [&](const char* indent, const std::string& name, const char* type,
                         int components, const std::string& raw) {
    xml << indent << "<DataArray type=\"" << type << "\"";
    if (!name.empty()) xml << " Name=\"" << name << "\"";
    if (components != 1) xml << " NumberOfComponents=\"" << components << "\"";
    xml << " format=\"appended\" offset=\"" << appended.size() << "\"/>\n";
    encoded = encode(raw, compress, appended) && encoded;
  };
  const auto cells = [&](const char* tag, const std::vector<std::int64_t>& conn,
                         const std::vector<std::int64_t>& offsets) {
    xml << "      <" << tag << ">\n";
    array("        ", "connectivity", "Int64", 1, bytes_of(conn));
    array("        ", "offsets", "Int64", 1, bytes_of(offsets));
    xml << "      </" << tag << ">\n";
  };
  const std::size_t npoints = points.size() / 3;
  xml << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
         "byte_order=\"LittleEndian\" header_type=\"UInt64\"";
  if (compress) xml << " compressor=\"vtkZLibDataCompressor\"";
  xml << ">\n  <PolyData>\n    <Piece NumberOfPoints=\"" << npoints << "\" NumberOfVerts=\""
      << verts.size() << "\" NumberOfLines=\"" << lines.size()
      << "\" NumberOfStrips=\"0\" NumberOfPolys=\"" << polys.size() << "\">\n";
  xml << "      <PointData>\n";
  for (const Array& a : point_data_) array("        ", a.name, a.type, a.components, a.bytes);
  xml << "      </PointData>\n      <CellData>\n";
  for (const Array& a : cell_data_) array("        ", a.name, a.type, a.components, a.bytes);
  xml << "      </CellData>\n      <Points>\n";
  array("        ", "", "Float32", 3, bytes_of(points));
  xml << "      </Points>\n";
  {
    std::vector<std::int64_t> offsets(verts.size());
    for (std::size_t k = 0; k < verts.size(); ++k) offsets[k] = static_cast<std::int64_t>(k + 1);
    cells("Verts", verts, offsets);
  }
  {
    std::vector<std::int64_t> conn, offsets;
    for (const auto& [a, b] : lines) {
      conn.push_back(a);
      conn.push_back(b);
      offsets.push_back(static_cast<std::int64_t>(conn.size()));
    }
    cells("Lines", conn, offsets);
  }
  {
    std::vector<std::int64_t> conn, offsets;
    for (const std::vector<std::int64_t>& p : polys) {
      conn.insert(conn.end(), p.begin(), p.end());
      offsets.push_back(static_cast<std::int64_t>(conn.size()));
    }
    cells("Polys", conn, offsets);
  }
  // the file's header says compressed for every array or none: one failed block, none
  if (!encoded) return serialise(false);
  xml << "    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _";
  std::string out = xml.str();
  out += appended;
  out += "\n  </AppendedData>\n</VTKFile>\n";
  return out;
}

}  // namespace sabodem::server
