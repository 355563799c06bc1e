// Thin RAII over the HDF5 C API: handles that close themselves and calls that
// throw ArchiveError with the failing operation named. Private to the archive
// library: no public header includes <hdf5.h>.
#pragma once

#include <hdf5.h>

#include <string>
#include <utility>

#include "vibrobed/archive/archive_error.hpp"

namespace vibrobed::archive {

class H5Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  H5Handle() = default;
  H5Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  H5Handle(H5Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), closer_(o.closer_) {}
  H5Handle& operator=(H5Handle&& o) noexcept {
    if (this != &o) {
      Reset();
      id_ = std::exchange(o.id_, -1);
      closer_ = o.closer_;
    }
    return *this;
  }
  ~H5Handle() { Reset(); }
  void Reset() {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = -1;
  }
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

// Throws when `id` is negative (HDF5's error convention).
inline hid_t Check(hid_t id, const std::string& what) {
  if (id < 0) throw ArchiveError("HDF5: " + what + " failed");
  return id;
}
inline void CheckStatus(herr_t status, const std::string& what) {
  if (status < 0) throw ArchiveError("HDF5: " + what + " failed");
}

inline H5Handle Plist(hid_t cls) { return {Check(H5Pcreate(cls), "H5Pcreate"), H5Pclose}; }
inline H5Handle Space(int rank, const hsize_t* dims, const hsize_t* max = nullptr) {
  return {Check(H5Screate_simple(rank, dims, max), "H5Screate_simple"), H5Sclose};
}
inline H5Handle StringType(std::size_t size) {
  H5Handle t{Check(H5Tcopy(H5T_C_S1), "H5Tcopy"), H5Tclose};
  CheckStatus(H5Tset_size(t.get(), size), "H5Tset_size");
  CheckStatus(H5Tset_strpad(t.get(), H5T_STR_NULLTERM), "H5Tset_strpad");
  return t;
}

// Silences HDF5's own error stack printing while alive (we report our own errors).
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

}  // namespace vibrobed::archive
