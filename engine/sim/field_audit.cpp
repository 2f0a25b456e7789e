#include "engine/sim/field_audit.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>

namespace htmsph {

namespace {

constexpr std::uint64_t kNan64 = 0x7ff8dead0badf00dULL;
constexpr std::uint32_t kNan32 = 0x7fc0dead;

template <class T>
std::span<std::byte> bytes_of(std::vector<T>& v) {
  return std::as_writable_bytes(std::span<T>(v.data(), v.size()));
}
std::span<std::byte> bytes_of(Column& v) {
  return std::as_writable_bytes(std::span<double>(v.data(), v.size()));
}

bool declared(const std::vector<Field>& fields, Field f) {
  return std::find(fields.begin(), fields.end(), f) != fields.end();
}

void fill(std::span<std::byte> b, const void* pattern, std::size_t size) {
  for (std::size_t at = 0; at + size <= b.size(); at += size) std::memcpy(b.data() + at, pattern, size);
}

}  // namespace

std::vector<FieldAudit::Array> FieldAudit::arrays(Field f) const {
  Particles& P = state_.particles;
  Links& L = state_.links;
  std::vector<Array> out;
  auto d = [&](auto& v) {  // a std::vector<double> or a Column
    out.push_back({bytes_of(v), Poison::nan64}); };
  auto s = [&](std::vector<float>& v) { out.push_back({bytes_of(v), Poison::nan32}); };
  auto flag = [&](std::vector<std::uint8_t>& v) { out.push_back({bytes_of(v), Poison::zero}); };
  auto fixed = [&](auto& v) { out.push_back({bytes_of(v), Poison::none}); };
  switch (f) {
    case Field::position: d(P.X); d(P.Y); break;
    case Field::volume: d(P.volume); break;
    case Field::mass: d(P.mass); break;
    case Field::group: fixed(P.groups); break;
    case Field::material: fixed(P.material); break;
    case Field::displacement: d(P.ux); d(P.uy); break;
    case Field::velocity: d(P.vx); d(P.vy); break;
    case Field::force: d(P.fx); d(P.fy); break;
    case Field::deformation: d(P.Fxx); d(P.Fxy); d(P.Fyx); d(P.Fyy); break;
    case Field::piola: d(P.Pxx); d(P.Pxy); d(P.Pyx); d(P.Pyy); break;
    case Field::stress: d(P.sxx); d(P.syy); d(P.sxy); d(P.szz); break;
    case Field::prestress: d(P.s0xx); d(P.s0yy); d(P.s0xy); d(P.s0zz); break;
    case Field::active: flag(P.active); break;
    case Field::pore_pressure: d(P.p); break;
    case Field::temperature: d(P.T); break;
    case Field::damage: d(P.D); break;
    case Field::water_velocity: d(P.vwx); d(P.vwy); break;
    case Field::conductivity: d(P.kappa); break;
    case Field::seepage_history: d(P.seep_ekk); d(P.seep_T); break;
    case Field::heat_history: d(P.heat_ekk); break;
    case Field::link_geometry:
      d(L.W); d(L.dWx); d(L.dWy); s(L.Wf); s(L.dWxf); s(L.dWyf);
      d(L.Bxx); d(L.Bxy); d(L.Byx); d(L.Byy);
      fixed(L.offsets); fixed(L.neighbour); fixed(L.twin);
      break;
    case Field::link_state: flag(L.intact); fixed(L.mode); fixed(L.broken_step); break;
    // held by the models (the contact springs) or scalars (the clock): not audited
    case Field::contact_slip:
    case Field::clock:
    case Field::count: break;
  }
  return out;
}

void FieldAudit::before(const KernelNode& node) {
  saved_.assign(field_count, {});
  for (int k = 0; k < field_count; ++k) {
    const auto f = static_cast<Field>(k);
    for (const Array& a : arrays(f)) saved_[k].insert(saved_[k].end(), a.bytes.begin(), a.bytes.end());
    if (declared(node.reads, f) || declared(node.writes, f)) continue;
    for (const Array& a : arrays(f)) {
      if (a.poison == Poison::nan64) fill(a.bytes, &kNan64, sizeof kNan64);
      if (a.poison == Poison::nan32) fill(a.bytes, &kNan32, sizeof kNan32);
      if (a.poison == Poison::zero) std::fill(a.bytes.begin(), a.bytes.end(), std::byte{0});
    }
  }
}

void FieldAudit::after(const KernelNode& node) {
  std::string error;  // the first undeclared write; thrown once every field is restored
  for (int k = 0; k < field_count; ++k) {
    const auto f = static_cast<Field>(k);
    if (declared(node.writes, f)) continue;
    const bool poisoned = !declared(node.reads, f);
    std::size_t at = 0;
    bool changed = false;
    for (const Array& a : arrays(f)) {
      if (poisoned && a.poison != Poison::none) {
        std::vector<std::byte> expect(a.bytes.size());
        if (a.poison == Poison::nan64) fill(expect, &kNan64, sizeof kNan64);
        if (a.poison == Poison::nan32) fill(expect, &kNan32, sizeof kNan32);
        changed = changed || !std::equal(a.bytes.begin(), a.bytes.end(), expect.begin());
      } else {
        changed = changed || !std::equal(a.bytes.begin(), a.bytes.end(), saved_[k].begin() + at);
      }
      at += a.bytes.size();
    }
    if (changed && error.empty()) {
      error = "kernel '" + node.name + "' writes field '" + std::string(field_name(f)) +
              "', which it declares " +
              (poisoned ? "neither as a read nor as a write" : "as a read only");
    }
    if (!poisoned) continue;
    at = 0;
    for (const Array& a : arrays(f)) {
      std::copy(saved_[k].begin() + at, saved_[k].begin() + at + a.bytes.size(), a.bytes.begin());
      at += a.bytes.size();
    }
  }
  if (!error.empty()) throw GraphError(error);
}

}  // namespace htmsph
