#include "engine/state/particles.hpp"

#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>

namespace htmsph {

int GroupTable::bit(std::string_view name) const {
  for (std::size_t b = 0; b < names.size(); ++b) {
    if (names[b] == name) return static_cast<int>(b);
  }
  return -1;
}

int GroupTable::add(std::string_view name) {
  if (const int b = bit(name); b >= 0) return b;
  if (names.size() >= 64) {
    throw std::length_error("more than 64 regions: cannot register '" + std::string(name) + "'");
  }
  names.emplace_back(name);
  return static_cast<int>(names.size() - 1);
}

namespace {

/// Components c = 0, 1, ... of `block` (size k n, or empty) as Columns.
void bind_block(std::vector<double>& block, std::initializer_list<Column*> columns) {
  const std::size_t m = block.size() / columns.size();
  std::size_t c = 0;
  for (Column* col : columns) *col = Column(m == 0 ? nullptr : block.data() + c++ * m, m);
}

}  // namespace

void Particles::bind() {
  bind_block(position_block, {&X, &Y});
  bind_block(displacement_block, {&ux, &uy});
  bind_block(velocity_block, {&vx, &vy});
  bind_block(stress_block, {&sxx, &syy, &sxy, &szz});
  bind_block(water_velocity_block, {&vwx, &vwy});
}

Particles& Particles::operator=(const Particles& o) {
  if (this != &o) {
    ParticleStorage::operator=(o);
    bind();
  }
  return *this;
}

Particles& Particles::operator=(Particles&& o) noexcept {
  if (this != &o) {
    ParticleStorage::operator=(std::move(o));
    bind();
    o.bind();
  }
  return *this;
}

void Particles::set_positions(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size()) {
    throw std::invalid_argument("set_positions: " + std::to_string(x.size()) + " x but " +
                                std::to_string(y.size()) + " y");
  }
  n = x.size();
  position_block.assign(x.begin(), x.end());
  position_block.insert(position_block.end(), y.begin(), y.end());
  bind();
}

void Particles::allocate(const FieldSet& fields) {
  auto zeros = [this](std::vector<double>& v) { v.assign(n, 0.0); };
  auto ones = [this](std::vector<double>& v) { v.assign(n, 1.0); };
  auto block = [this](std::vector<double>& v, std::size_t k) { v.assign(k * n, 0.0); };
  if (has(fields, Field::displacement)) block(displacement_block, 2);
  if (has(fields, Field::velocity)) block(velocity_block, 2);
  if (has(fields, Field::force)) { zeros(fx); zeros(fy); }
  if (has(fields, Field::deformation)) { ones(Fxx); zeros(Fxy); zeros(Fyx); ones(Fyy); }
  if (has(fields, Field::piola)) { zeros(Pxx); zeros(Pxy); zeros(Pyx); zeros(Pyy); }
  if (has(fields, Field::stress)) block(stress_block, 4);
  if (has(fields, Field::prestress)) { zeros(s0xx); zeros(s0yy); zeros(s0xy); zeros(s0zz); }
  if (has(fields, Field::active)) active.assign(n, 1);
  if (has(fields, Field::pore_pressure)) zeros(p);
  if (has(fields, Field::temperature)) zeros(T);
  if (has(fields, Field::water_velocity)) block(water_velocity_block, 2);
  if (has(fields, Field::conductivity)) zeros(kappa);
  if (has(fields, Field::seepage_history)) { zeros(seep_ekk); zeros(seep_T); }
  if (has(fields, Field::heat_history)) zeros(heat_ekk);
  if (has(fields, Field::damage)) zeros(D);
  present |= fields;
  bind();
}

std::size_t Particles::bytes() const {
  std::size_t total = groups.size() * sizeof(std::uint64_t) +
                      material.size() * sizeof(std::uint16_t) + active.size();
  for (const auto* v : {&position_block, &displacement_block, &velocity_block, &stress_block,
                        &water_velocity_block, &volume, &mass, &fx, &fy, &Fxx, &Fxy, &Fyx, &Fyy,
                        &Pxx, &Pxy, &Pyx, &Pyy, &s0xx, &s0yy, &s0xy, &s0zz, &p, &T, &kappa,
                        &seep_ekk, &seep_T, &heat_ekk, &D}) {
    total += v->size() * sizeof(double);
  }
  return total;
}

// Every member of ParticleStorage but n and present is a std::vector (26 of one size, 5
// blocks of k of that size); Particles adds 12 Columns over the blocks.
static_assert(sizeof(ParticleStorage) ==
                  sizeof(std::size_t) + sizeof(FieldSet) + 31 * sizeof(std::vector<double>),
              "a Particles array was added or removed: list it in particle_arrays() and "
              "update the count here (checkpoints save every array listed there)");
static_assert(sizeof(Particles) == sizeof(ParticleStorage) + 12 * sizeof(Column),
              "a Particles array was added or removed: list it in particle_arrays() and "
              "update the count here (checkpoints save every array listed there)");

std::vector<ParticleArray> particle_arrays(Particles& p) {
  return {{"X", &p.X},         {"Y", &p.Y},         {"volume", &p.volume},
          {"mass", &p.mass},   {"groups", &p.groups}, {"material", &p.material},
          {"ux", &p.ux},       {"uy", &p.uy},       {"vx", &p.vx},
          {"vy", &p.vy},       {"fx", &p.fx},       {"fy", &p.fy},
          {"Fxx", &p.Fxx},     {"Fxy", &p.Fxy},     {"Fyx", &p.Fyx},
          {"Fyy", &p.Fyy},     {"Pxx", &p.Pxx},     {"Pxy", &p.Pxy},
          {"Pyx", &p.Pyx},     {"Pyy", &p.Pyy},     {"sxx", &p.sxx},
          {"syy", &p.syy},     {"sxy", &p.sxy},     {"szz", &p.szz},
          {"s0xx", &p.s0xx},   {"s0yy", &p.s0yy},   {"s0xy", &p.s0xy},
          {"s0zz", &p.s0zz},   {"active", &p.active}, {"p", &p.p},
          {"T", &p.T},         {"vwx", &p.vwx},     {"vwy", &p.vwy},
          {"kappa", &p.kappa}, {"seep_ekk", &p.seep_ekk}, {"seep_T", &p.seep_T},
          {"heat_ekk", &p.heat_ekk}, {"D", &p.D}};
}

}  // namespace htmsph
