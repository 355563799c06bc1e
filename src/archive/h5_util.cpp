#include "h5_util.hpp"

#include <cstring>

namespace vibrobed::archive {

void WriteStringAttribute(hid_t object, const char* name, const std::string& value) {
  H5Handle type = StringType(std::max<std::size_t>(1, value.size() + 1));
  H5Handle space{Check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose};
  H5Handle attr{Check(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      std::string("create attribute ") + name),
                H5Aclose};
  CheckStatus(H5Awrite(attr.get(), type.get(), value.c_str()), std::string("write attribute ") + name);
}

void WriteIntAttribute(hid_t object, const char* name, std::int64_t value) {
  H5Handle space{Check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose};
  H5Handle attr{Check(H5Acreate2(object, name, H5T_NATIVE_INT64, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      std::string("create attribute ") + name),
                H5Aclose};
  CheckStatus(H5Awrite(attr.get(), H5T_NATIVE_INT64, &value), std::string("write attribute ") + name);
}

namespace {

// An attribute read into one value must hold exactly one element: one stored
// as an array (a foreign or damaged file) would overflow the buffer.
void CheckOneElement(hid_t attr, const char* name) {
  H5Handle space{H5Aget_space(attr), H5Sclose};
  if (!space || H5Sget_simple_extent_npoints(space.get()) != 1) {
    throw ArchiveError(std::string("attribute '") + name + "' is not a single value");
  }
}

}  // namespace

std::string ReadStringAttribute(hid_t object, const char* name) {
  QuietErrors quiet;
  if (H5Aexists(object, name) <= 0) throw ArchiveError(std::string("missing attribute '") + name + "'");
  H5Handle attr{Check(H5Aopen(object, name, H5P_DEFAULT), std::string("open attribute ") + name), H5Aclose};
  CheckOneElement(attr.get(), name);
  H5Handle file_type{Check(H5Aget_type(attr.get()), "H5Aget_type"), H5Tclose};
  if (H5Tget_class(file_type.get()) != H5T_STRING || H5Tis_variable_str(file_type.get()) > 0) {
    throw ArchiveError(std::string("attribute '") + name + "' is not a fixed-length string");
  }
  const std::size_t size = H5Tget_size(file_type.get());
  if (size == 0 || size > kMaxStringAttribute) {
    throw ArchiveError(std::string("attribute '") + name + "' has an implausible size");
  }
  H5Handle type = StringType(size);
  std::string value(size, '\0');
  CheckStatus(H5Aread(attr.get(), type.get(), value.data()), std::string("read attribute ") + name);
  value.resize(std::strlen(value.c_str()));
  return value;
}

std::int64_t ReadIntAttribute(hid_t object, const char* name) {
  QuietErrors quiet;
  if (H5Aexists(object, name) <= 0) throw ArchiveError(std::string("missing attribute '") + name + "'");
  H5Handle attr{Check(H5Aopen(object, name, H5P_DEFAULT), std::string("open attribute ") + name), H5Aclose};
  CheckOneElement(attr.get(), name);
  H5Handle file_type{Check(H5Aget_type(attr.get()), "H5Aget_type"), H5Tclose};
  if (H5Tget_class(file_type.get()) != H5T_INTEGER || H5Tget_size(file_type.get()) > sizeof(std::int64_t)) {
    throw ArchiveError(std::string("attribute '") + name + "' is not an integer");
  }
  std::int64_t value = 0;
  CheckStatus(H5Aread(attr.get(), H5T_NATIVE_INT64, &value), std::string("read attribute ") + name);
  return value;
}

std::string JoinLines(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& item : items) s += (s.empty() ? "" : "\n") + item;
  return s;
}

std::vector<std::string> SplitLines(const std::string& s) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (start < s.size()) {
    const std::size_t end = s.find('\n', start);
    items.push_back(s.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return items;
}

std::string FixedString(const std::string& s, std::size_t size) {
  std::string out(size, '\0');
  std::memcpy(out.data(), s.data(), std::min(s.size(), size - 1));
  return out;
}

void WriteRowSlab(hid_t ds, hid_t mem_type, hid_t dxpl, std::int64_t row, const void* data, std::size_t count,
                  const char* name) {
  H5Handle file_space{Check(H5Dget_space(ds), "H5Dget_space"), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(file_space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(file_space.get(), dims.data(), nullptr);
  std::vector<hsize_t> start(dims.size(), 0), block(dims);
  start[0] = static_cast<hsize_t>(row);
  block[0] = 1;
  hsize_t per_row = 1;
  for (std::size_t k = 1; k < dims.size(); ++k) per_row *= dims[k];
  if (static_cast<hsize_t>(row) >= dims[0]) throw ArchiveError(std::string("row out of range in ") + name);
  if (count > per_row) count = per_row;
  if (count == 0) return;
  // Write the first `count` elements of the row (a prefix in row-major order).
  if (count != per_row && dims.size() > 2) throw ArchiveError(std::string("partial row in ") + name);
  if (dims.size() == 2) block[1] = count;
  CheckStatus(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, block.data(), nullptr),
              "select hyperslab");
  const hsize_t mem_dims[1] = {count};
  H5Handle mem_space = Space(1, mem_dims);
  CheckStatus(H5Dwrite(ds, mem_type, mem_space.get(), file_space.get(), dxpl, data), std::string("write ") + name);
}

std::int64_t Rows(hid_t ds) {
  H5Handle space{Check(H5Dget_space(ds), "H5Dget_space"), H5Sclose};
  hsize_t dims[1] = {0};
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  return static_cast<std::int64_t>(dims[0]);
}
std::vector<std::string> ReadStrings(hid_t ds, std::size_t size, hid_t dxpl) {
  {
    H5Handle file_type{Check(H5Dget_type(ds), "H5Dget_type"), H5Tclose};
    if (H5Tget_class(file_type.get()) != H5T_STRING || H5Tis_variable_str(file_type.get()) > 0) {
      throw ArchiveError("a text dataset is not of fixed-length strings");
    }
  }
  H5Handle type = StringType(size);
  std::vector<char> raw = [&] {
    H5Handle space{Check(H5Dget_space(ds), "H5Dget_space"), H5Sclose};
    const hssize_t n = H5Sget_simple_extent_npoints(space.get());
    std::vector<char> r(static_cast<std::size_t>(n) * size);
    if (!r.empty()) CheckStatus(H5Dread(ds, type.get(), H5S_ALL, H5S_ALL, dxpl, r.data()), "read strings");
    return r;
  }();
  std::vector<std::string> out;
  for (std::size_t k = 0; k < raw.size(); k += size) out.emplace_back(raw.data() + k, strnlen(raw.data() + k, size));
  return out;
}

}  // namespace vibrobed::archive
