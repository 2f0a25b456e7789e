#pragma once
// Private to engine/io: RAII ownership of HDF5 identifiers and the one way HDF5 failures
// become ResultFileError. Included only by engine/io/*.cpp (the public header stays free of
// <hdf5.h>).
#include <hdf5.h>

#include <string>
#include <utility>

#include "engine/io/result_file.hpp"

namespace htmsph::h5 {

/// Owns one hid_t and closes it with the matching H5?close on destruction.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { reset(); }
  Handle(Handle&& other) noexcept
      : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      closer_ = other.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  [[nodiscard]] hid_t get() const { return id_; }
  [[nodiscard]] bool valid() const { return id_ >= 0; }
  explicit operator bool() const { return valid(); }

  /// Close now; returns false when HDF5 reported a failure while closing.
  bool reset() {
    bool ok = true;
    if (id_ >= 0 && closer_ != nullptr) ok = closer_(id_) >= 0;
    id_ = H5I_INVALID_HID;
    return ok;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

inline Handle file(hid_t id) { return {id, H5Fclose}; }
inline Handle group(hid_t id) { return {id, H5Gclose}; }
inline Handle dataset(hid_t id) { return {id, H5Dclose}; }
inline Handle space(hid_t id) { return {id, H5Sclose}; }
inline Handle type(hid_t id) { return {id, H5Tclose}; }
inline Handle attribute(hid_t id) { return {id, H5Aclose}; }
inline Handle plist(hid_t id) { return {id, H5Pclose}; }

/// Turn off HDF5's printing of error stacks. In the thread-safe library the default error
/// stack is per thread, so every entry point of engine/io calls this on its own thread.
///
/// The first call also tells the library not to install its exit handler (H5dont_atexit,
/// effective before the library's first use, which every reader and writer makes through
/// here): HDF5 1.10 keeps a file whose H5Fclose failed (a full disk) in its table of open
/// objects after freeing it, and the exit handler would close it again and crash. Every
/// writer closes its own files; the process's memory goes back to the system at exit.
inline void silence_errors() {
  static const bool no_exit_handler = H5dont_atexit() >= 0;
  (void)no_exit_handler;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

/// The most specific message on this thread's HDF5 error stack ("" when empty), shortened
/// to the system's message where HDF5 quotes one ("Permission denied").
inline std::string innermost_error() {
  std::string message;
  auto walk = [](unsigned n, const H5E_error2_t* err, void* out) -> herr_t {
    if (n == 0 && err != nullptr && err->desc != nullptr) {
      *static_cast<std::string*>(out) = err->desc;
    }
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk, &message);
  H5Eclear2(H5E_DEFAULT);
  const std::string key = "error message = '";
  if (const auto at = message.find(key); at != std::string::npos) {
    const auto begin = at + key.size();
    const auto end = message.find('\'', begin);
    if (end != std::string::npos) message = message.substr(begin, end - begin);
  }
  return message;
}

/// "FILE: WHAT: detail" with the HDF5 detail when there is one.
inline ResultFileError error(const std::string& file, const std::string& what) {
  std::string message = file + ": " + what;
  if (const std::string detail = innermost_error(); !detail.empty()) message += " (" + detail + ")";
  return ResultFileError(message);
}

/// Throw error(file, what) when an HDF5 call returned a negative status or identifier.
template <typename Status>
Status check(Status status, const std::string& file, const std::string& what) {
  if (status < 0) throw error(file, what);
  return status;
}

}  // namespace htmsph::h5
