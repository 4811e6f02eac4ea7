#include "stride/hybrid/hybrid_system.hpp"

#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace stride::hybrid {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("HybridSystem: " + what); }

}  // namespace

HybridSystem::HybridSystem(std::vector<Mode> modes) : modes_(std::move(modes)) {
  if (modes_.empty()) fail("expected at least one mode, got 0");
  std::unordered_map<std::string, int> index;
  for (int m = 0; m < num_modes(); ++m) {
    const Mode& mode = modes_[static_cast<size_t>(m)];
    if (mode.name.empty()) fail("mode " + std::to_string(m) + " has an empty name");
    if (!index.emplace(mode.name, m).second) fail("two modes are called '" + mode.name + "'");
    if (mode.dimension <= 0) {
      fail("mode '" + mode.name + "': expected a positive dimension, got " + std::to_string(mode.dimension));
    }
    if (!mode.flow.rhs) fail("mode '" + mode.name + "' has no flow (Flow::rhs is empty)");
  }
  targets_.resize(modes_.size());
  for (int m = 0; m < num_modes(); ++m) {
    const Mode& mode = modes_[static_cast<size_t>(m)];
    for (size_t g = 0; g < mode.guards.size(); ++g) {
      const Guard& guard = mode.guards[g];
      const std::string where = "guard '" + guard.name + "' of mode '" + mode.name + "'";
      if (!guard.function) fail(where + " has no function");
      int target = m;
      if (!guard.target_mode.empty()) {
        auto it = index.find(guard.target_mode);
        if (it == index.end()) fail(where + " targets unknown mode '" + guard.target_mode + "'");
        target = it->second;
      }
      const int target_dim = modes_[static_cast<size_t>(target)].dimension;
      if (!guard.reset && target_dim != mode.dimension) {
        fail(where + " has no reset but changes dimension: expected " + std::to_string(mode.dimension) +
             ", target mode has " + std::to_string(target_dim));
      }
      targets_[static_cast<size_t>(m)].push_back(target);
    }
  }
}

const Mode& HybridSystem::mode(int index) const {
  if (index < 0 || index >= num_modes()) {
    fail("mode index " + std::to_string(index) + " out of range [0, " + std::to_string(num_modes()) + ")");
  }
  return modes_[static_cast<size_t>(index)];
}

int HybridSystem::mode_index(std::string_view name) const {
  for (int m = 0; m < num_modes(); ++m) {
    if (modes_[static_cast<size_t>(m)].name == name) return m;
  }
  fail("unknown mode '" + std::string(name) + "'");
}

int HybridSystem::target_of(int mode_idx, int guard) const {
  const Mode& m = mode(mode_idx);
  if (guard < 0 || guard >= static_cast<int>(m.guards.size())) {
    fail("guard index " + std::to_string(guard) + " out of range for mode '" + m.name + "'");
  }
  return targets_[static_cast<size_t>(mode_idx)][static_cast<size_t>(guard)];
}

int HybridSystem::guard_index(int mode_idx, std::string_view name) const {
  const Mode& m = mode(mode_idx);
  for (size_t g = 0; g < m.guards.size(); ++g) {
    if (m.guards[g].name == name) return static_cast<int>(g);
  }
  return -1;
}

}  // namespace stride::hybrid
