// SPDX-License-Identifier: MIT
// The layout walked is that of the NetCDF classic format specification (Unidata, "NetCDF
// File Format Specification"): big-endian; counts and lengths are 4 bytes (8 in CDF-5);
// names and attribute values are padded to 4 bytes; a list is ABSENT (two zeros) or a tag
// (10 dimensions, 11 variables, 12 attributes) and its number of elements.
#include "netcdf_classic_header.hpp"

#include <cstdint>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

namespace skyobs::sim {
namespace {

constexpr std::uint32_t kTagDimension = 10;
constexpr std::uint32_t kTagVariable = 11;
constexpr std::uint32_t kTagAttribute = 12;

class Header {
 public:
  Header(std::ifstream& in, std::uint64_t file_size, int version)
      : in_(in), size_(file_size), wide_(version == 5), offset64_(version != 1) {}

  std::uint64_t position() const { return pos_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(fmt::format("classic NetCDF header at byte {}: {}", pos_, what));
  }

  std::uint64_t big_endian(int bytes) {
    unsigned char b[8] = {};
    if (size_ - pos_ < static_cast<std::uint64_t>(bytes)) fail("the file ends inside the header");
    in_.read(reinterpret_cast<char*>(b), bytes);
    if (!in_) fail("cannot read the header");
    pos_ += static_cast<std::uint64_t>(bytes);
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = v << 8 | b[i];
    return v;
  }
  std::uint32_t u32() { return static_cast<std::uint32_t>(big_endian(4)); }
  std::uint64_t count() { return big_endian(wide_ ? 8 : 4); }

  // `n` elements of at least `each` bytes must fit in what is left of the file.
  void check_fits(std::uint64_t n, std::uint64_t each, const char* what) const {
    if (n > (size_ - pos_) / each) {
      fail(fmt::format("{} {} cannot fit in the {} bytes left", n, what, size_ - pos_));
    }
  }

  void skip(std::uint64_t bytes, const char* what) {
    check_fits(bytes, 1, what);
    in_.seekg(static_cast<std::streamoff>(bytes), std::ios::cur);
    pos_ += bytes;
  }

  void name() {
    const std::uint64_t n = count();
    skip((n + 3) / 4 * 4, "name bytes");
  }

  // A list's tag and number of elements; 0 elements for ABSENT.
  std::uint64_t list(std::uint32_t tag, const char* what) {
    const std::uint32_t t = u32();
    const std::uint64_t n = count();
    if (t == 0 && n == 0) return 0;
    if (t != tag) fail(fmt::format("expected the {} list (tag {}), found tag {}", what, tag, t));
    return n;
  }

  void attributes() {
    const std::uint64_t n = list(kTagAttribute, "attribute");
    check_fits(n, wide_ ? 20 : 12, "attributes");  // name count, type, value count
    for (std::uint64_t i = 0; i < n; ++i) {
      name();
      const std::uint32_t type = u32();
      const std::uint64_t values = count();
      const std::uint64_t bytes = type_size(type);
      check_fits(values, bytes, "attribute values");
      skip((values * bytes + 3) / 4 * 4, "attribute values");
    }
  }

  std::uint64_t type_size(std::uint32_t type) const {
    switch (type) {
      case 1:  // byte
      case 2:  // char
      case 7:  // ubyte (CDF-5)
        return 1;
      case 3:  // short
      case 8:  // ushort (CDF-5)
        return 2;
      case 4:  // int
      case 5:  // float
      case 9:  // uint (CDF-5)
        return 4;
      case 6:   // double
      case 10:  // int64 (CDF-5)
      case 11:  // uint64 (CDF-5)
        return 8;
      default:
        fail(fmt::format("unknown type {}", type));
    }
  }

  void walk() {
    (void)count();  // numrecs
    const std::uint64_t dims = list(kTagDimension, "dimension");
    check_fits(dims, wide_ ? 16 : 8, "dimensions");
    for (std::uint64_t i = 0; i < dims; ++i) {
      name();
      (void)count();  // the length: NetCDF checks at open that the data fit in the file
    }
    attributes();
    const std::uint64_t vars = list(kTagVariable, "variable");
    check_fits(vars, wide_ ? 48 : 24, "variables");
    for (std::uint64_t i = 0; i < vars; ++i) {
      name();
      const std::uint64_t ndims = count();
      check_fits(ndims, wide_ ? 8 : 4, "dimension ids of a variable");
      for (std::uint64_t d = 0; d < ndims; ++d) {
        if (count() >= dims)
          fail(fmt::format("a variable's dimension id is not one of the {}", dims));
      }
      attributes();
      (void)type_size(u32());
      (void)count();                        // vsize
      (void)big_endian(offset64_ ? 8 : 4);  // begin
    }
  }

 private:
  std::ifstream& in_;
  std::uint64_t size_;
  std::uint64_t pos_ = 4;  // after the magic
  bool wide_;
  bool offset64_;
};

}  // namespace

std::string classic_header_error(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "";  // nc_open names what is wrong
  const auto size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  char magic[4] = {};
  if (size < 4 || !in.read(magic, 4)) return "";
  if (magic[0] != 'C' || magic[1] != 'D' || magic[2] != 'F') return "";
  if (magic[3] != 1 && magic[3] != 2 && magic[3] != 5) return "";
  try {
    Header(in, size, magic[3]).walk();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace skyobs::sim
