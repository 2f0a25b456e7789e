#pragma once
// One component of a block-stored particle field. The k components of such a field lie one
// after another in a single allocation that its Particles owns (component-major: n values
// of the first component, then n of the second, ...), so that a client can view the whole
// field as an (n, k) array with strides (8, 8 n) without copying it (python/, the C API).
// A Column is a fixed-size view (a contiguous range: std::span takes it): kernels index it
// like the std::vector of the other fields.
#include <cstddef>

namespace htmsph {

class Column {
 public:
  using value_type = double;
  using size_type = std::size_t;
  using iterator = double*;
  using const_iterator = const double*;

  Column() = default;
  Column(double* data, std::size_t size) : data_(data), size_(size) {}
  // A copy would alias the field (`auto u = p.ux` reads as a copy of the values): copy the
  // values explicitly (std::vector<double>(c.begin(), c.end())). Particles rebinds its
  // Columns on a copy or move of the storage.
  Column(const Column&) = delete;
  Column& operator=(const Column&) = delete;
  Column(Column&&) noexcept = default;
  Column& operator=(Column&&) noexcept = default;
  ~Column() = default;

  double& operator[](std::size_t i) { return data_[i]; }
  const double& operator[](std::size_t i) const { return data_[i]; }
  [[nodiscard]] double* data() { return data_; }
  [[nodiscard]] const double* data() const { return data_; }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  double* begin() { return data_; }
  double* end() { return data_ + size_; }
  [[nodiscard]] const double* begin() const { return data_; }
  [[nodiscard]] const double* end() const { return data_ + size_; }

  /// Equal values (as std::vector's ==).
  friend bool operator==(const Column& a, const Column& b) {
    if (a.size_ != b.size_) return false;
    for (std::size_t i = 0; i < a.size_; ++i) {
      if (!(a.data_[i] == b.data_[i])) return false;
    }
    return true;
  }

 private:
  double* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace htmsph
