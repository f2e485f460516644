// One VTK XML PolyData file (.vtp) in the form ParaView reads fastest and smallest: every array in
// an appended block of raw little-endian bytes (header_type UInt64), zlib-compressed in 32 KiB
// blocks when the build has zlib (vtkZLibDataCompressor's layout). Text arrays would be 3-4 times
// the size and parse slowly; a picture of a 1000-boulder snapshot is then a few tens of kB.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sabodem::server {

class VtkPolyData {
 public:
  // Cells are ordered as VTK numbers them: all vertices, then all lines, then all polygons; cell
  // arrays list their values in that order.
  std::vector<float> points;                                 // 3 per point
  std::vector<std::int64_t> verts;                           // one point id per vertex cell
  std::vector<std::pair<std::int64_t, std::int64_t>> lines;  // two point ids per line cell
  std::vector<std::vector<std::int64_t>> polys;              // point ids per polygon

  void point_floats(const std::string& name, const std::vector<float>& v, int components = 1);
  void point_ints(const std::string& name, const std::vector<std::int32_t>& v);
  void point_uints(const std::string& name, const std::vector<std::uint32_t>& v);
  void cell_floats(const std::string& name, const std::vector<float>& v, int components = 1);
  void cell_ints(const std::string& name, const std::vector<std::int32_t>& v);

  // compress: zlib blocks (ignored, raw bytes, when the build has no zlib)
  std::string serialise(bool compress) const;
  // whether serialise(true) compresses in this build
  static bool can_compress();

 private:
  struct Array {
    std::string name;
    const char* type;  // VTK type name: Float32, Int32, UInt32, Int64
    int components;
    std::string bytes;  // little-endian values
  };
  std::vector<Array> point_data_, cell_data_;
};

}  // namespace sabodem::server
