// The link cache file: inputs and links of one discretisation, with a checksum.
//
//   "HTMSPHL1"  magic and version (8 bytes)
//   inputs      kernel shape (u32), support (f64), gradient correction (u8), flaw links
//               kept (u8), flaws (count u64, then x0 y0 x1 y1 f64 each), X, Y, area
//   links       offsets, neighbour, twin, W, dWx, dWy, intact, mode, broken_step, Bxx,
//               Bxy, Byx, Byy, singular_corrections (u64)
//   checksum    FNV-1a 64 over the 8-byte words of every byte before it (u64)
// Every array is its length (u64) and then its elements, little-endian as in memory.
#include "engine/sweep/link_cache.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string_view>
#include <type_traits>
#include <vector>

#include "engine/sweep/files.hpp"

namespace htmsph::sweep {

namespace fs = std::filesystem;

namespace {

// Every array of Links is in the file but the float copies (derived: the run rounds them
// from the doubles, set_float_copies): a new one must be added to write_links and read_links
// (this counts 13 arrays, the 3 float copies and the singular count).
static_assert(sizeof(Links) == 16 * sizeof(std::vector<double>) + sizeof(std::size_t),
              "Links changed: add the new member to the link cache file (write_links, read_links)");

constexpr std::string_view magic = "HTMSPHL1";

/// FNV-1a over 8-byte words (then the last bytes one by one): a checksum and a key, not a
/// cryptographic hash; words make it about 8 times as fast as FNV-1a over bytes.
std::uint64_t fnv1a(std::string_view bytes) {
  constexpr std::uint64_t prime = 1099511628211ull;
  std::uint64_t h = 1469598103934665603ull;
  std::size_t k = 0;
  for (; k + 8 <= bytes.size(); k += 8) {
    std::uint64_t w = 0;
    std::memcpy(&w, bytes.data() + k, 8);
    h = (h ^ w) * prime;
  }
  for (; k < bytes.size(); ++k) h = (h ^ static_cast<unsigned char>(bytes[k])) * prime;
  return h;
}

/// The whole of `file`; false when it cannot be opened or read.
bool read_file(const fs::path& file, std::string& bytes) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const off_t size = ::lseek(fd, 0, SEEK_END);
  bool ok = size >= 0 && ::lseek(fd, 0, SEEK_SET) == 0;
  if (ok) {
    bytes.resize(static_cast<std::size_t>(size));
    std::size_t done = 0;
    while (ok && done < bytes.size()) {
      const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      ok = n > 0;
      if (ok) done += static_cast<std::size_t>(n);
    }
  }
  ::close(fd);
  return ok;
}

template <class T>
void put(std::string& out, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <class T>
void put_array(std::string& out, std::span<const T> a) {
  put(out, static_cast<std::uint64_t>(a.size()));
  out.append(reinterpret_cast<const char*>(a.data()), a.size_bytes());
}

/// The inputs of build_links as bytes: the start of the file, and the key's input.
std::string input_bytes(std::span<const double> X, std::span<const double> Y, std::span<const double> area,
                        const LinkOptions& o) {
  std::string out(magic);
  put(out, static_cast<std::uint32_t>(o.kernel.shape));
  put(out, o.kernel.support);
  put(out, static_cast<std::uint8_t>(o.gradient_correction ? 1 : 0));
  put(out, static_cast<std::uint8_t>(o.keep_flaw_links ? 1 : 0));
  put(out, static_cast<std::uint64_t>(o.flaws.size()));
  for (const Flaw& f : o.flaws) {
    for (const double v : {f.start[0], f.start[1], f.end[0], f.end[1]}) put(out, v);
  }
  put_array(out, X);
  put_array(out, Y);
  put_array(out, area);
  return out;
}

template <class T>
void put_vec(std::string& out, const std::vector<T>& v) {
  put_array(out, std::span<const T>(v));
}

/// f(array) for every array of the links in the file's order, while f returns true (the
/// float copies are derived: not stored).
template <class L, class F>
bool each_link_array(L& l, F&& f) {
  return f(l.offsets) && f(l.neighbour) && f(l.twin) && f(l.W) && f(l.dWx) && f(l.dWy) &&
         f(l.intact) && f(l.mode) && f(l.broken_step) && f(l.Bxx) && f(l.Bxy) && f(l.Byx) &&
         f(l.Byy);
}

void write_links(std::string& out, const Links& l) {
  each_link_array(l, [&out](const auto& v) {
    put_vec(out, v);
    return true;
  });
  put(out, static_cast<std::uint64_t>(l.singular_corrections));
}

/// Reads the link section; false when the bytes end early or an array is implausible.
class Reader {
 public:
  explicit Reader(std::string_view bytes) : b_(bytes) {}
  template <class T>
  bool get(T& v) {
    if (b_.size() - at_ < sizeof v) return false;
    std::memcpy(&v, b_.data() + at_, sizeof v);
    at_ += sizeof v;
    return true;
  }
  template <class T>
  bool get_vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    if (!get(n) || n > (b_.size() - at_) / sizeof(T)) return false;
    v.resize(n);
    std::memcpy(v.data(), b_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return true;
  }
  [[nodiscard]] bool at_end() const { return at_ == b_.size(); }

 private:
  std::string_view b_;
  std::size_t at_ = 0;
};

bool read_links(std::string_view bytes, Links& l) {
  Reader r(bytes);
  std::uint64_t singular = 0;
  const bool ok = each_link_array(l, [&r](auto& v) { return r.get_vec(v); }) && r.get(singular) &&
                  r.at_end();
  l.singular_corrections = static_cast<std::size_t>(singular);
  return ok;
}

/// The links of `file` when it holds these inputs whole; else "" in `note` when there is no
/// file, or why it was not taken.
bool load(const fs::path& file, const std::string& inputs, Links& links, std::string& note) {
  std::string bytes;
  if (!read_file(file, bytes)) return false;  // no file yet
  if (bytes.size() < inputs.size() + sizeof(std::uint64_t)) {
    note = "shorter than its inputs (damaged)";
    return false;
  }
  std::uint64_t sum = 0;
  std::memcpy(&sum, bytes.data() + bytes.size() - sizeof sum, sizeof sum);
  const std::string_view body(bytes.data(), bytes.size() - sizeof sum);
  if (fnv1a(body) != sum) {
    note = "checksum mismatch (damaged)";
    return false;
  }
  if (body.compare(0, inputs.size(), inputs) != 0) {
    note = "holds the links of other particles or options (a key collision)";
    return false;
  }
  if (!read_links(body.substr(inputs.size()), links)) {
    note = "link arrays do not parse (damaged)";
    return false;
  }
  return true;
}

/// `bytes` into `file` by a temporary of this process and a rename.
void store(const fs::path& file, const std::string& bytes) {
  char host[256] = "host";
  ::gethostname(host, sizeof host - 1);
  write_file_atomic(file, bytes, ".tmp." + std::string(host) + "." + std::to_string(::getpid()));
}

/// An exclusive flock on a file, released on destruction; a no-op where flock fails.
class KeyLock {
 public:
  explicit KeyLock(const fs::path& path) : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ >= 0) {
      while (::flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
      }
    }
  }
  ~KeyLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  KeyLock(const KeyLock&) = delete;
  KeyLock& operator=(const KeyLock&) = delete;

 private:
  int fd_;
};

std::string hex(std::uint64_t v) {
  static const char digits[] = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) s[static_cast<std::size_t>(i)] = digits[v & 15];
  return s;
}

}  // namespace

std::uint64_t link_key(std::span<const double> X, std::span<const double> Y, std::span<const double> area,
                       const LinkOptions& options) {
  return fnv1a(input_bytes(X, Y, area, options));
}

Links cached_links(const fs::path& dir, std::span<const double> X, std::span<const double> Y,
                   std::span<const double> area, const LinkOptions& options, LinkCacheUse* use) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create the link cache folder: " + ec.message());
  std::string bytes = input_bytes(X, Y, area, options);
  const std::string name = hex(fnv1a(bytes));
  const fs::path file = dir / (name + ".links");
  LinkCacheUse u;
  u.file = file;
  Links links;
  {
    const KeyLock lock(dir / (name + ".lock"));
    if (!load(file, bytes, links, u.note)) {
      links = build_links(X, Y, area, options);
      u.built = true;
      const std::size_t inputs = bytes.size();
      write_links(bytes, links);
      put(bytes, fnv1a(bytes));
      store(file, bytes);
      bytes.resize(inputs);
    }
  }
  u.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (use) *use = u;
  return links;
}

}  // namespace htmsph::sweep
