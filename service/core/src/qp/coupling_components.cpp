#include "fleet/qp/coupling_components.hpp"

#include <cstdint>
#include <numeric>
#include <stdexcept>

namespace fleet {

namespace {
constexpr std::size_t kNone = SIZE_MAX;
}  // namespace

std::size_t CouplingComponents::find(std::size_t x) {
  while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
  return x;
}

void CouplingComponents::build(std::size_t agents, const std::vector<LinearRow>& rows,
                               const std::vector<char>& movable) {
  parent_.resize(agents);
  std::iota(parent_.begin(), parent_.end(), std::size_t{0});
  component_.assign(agents, kNone);
  cursor_.assign(agents, kNone);  // root -> component id, while numbering
  auto owner = [&](const LinearRow& r) -> std::size_t {
    const auto i = static_cast<std::size_t>(r.i);
    if (movable[i]) return i;
    if (r.j != kNoAgent && movable[static_cast<std::size_t>(r.j)]) return static_cast<std::size_t>(r.j);
    throw std::invalid_argument("CouplingComponents: a row names no movable agent");
  };
  for (const LinearRow& r : rows) {
    const auto i = static_cast<std::size_t>(r.i);
    if (r.j == kNoAgent) continue;
    const auto j = static_cast<std::size_t>(r.j);
    if (movable[i] && movable[j]) parent_[find(i)] = find(j);
  }
  for (const LinearRow& r : rows) {  // marks the movable agents that have a row
    component_[owner(r)] = 0;
    if (r.j != kNoAgent && movable[static_cast<std::size_t>(r.j)]) component_[static_cast<std::size_t>(r.j)] = 0;
  }

  // Number components by their smallest agent, then count agents and rows per component.
  agent_start_.assign(1, 0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < agents; ++i) {
    if (component_[i] == kNone) continue;
    const std::size_t root = find(i);
    if (cursor_[root] == kNone) cursor_[root] = count++;
    component_[i] = cursor_[root];
  }
  agent_start_.assign(count + 1, 0);
  row_start_.assign(count + 1, 0);
  for (std::size_t i = 0; i < agents; ++i)
    if (component_[i] != kNone) ++agent_start_[component_[i] + 1];
  for (const LinearRow& r : rows) ++row_start_[component_[owner(r)] + 1];
  for (std::size_t c = 0; c < count; ++c) {
    agent_start_[c + 1] += agent_start_[c];
    row_start_[c + 1] += row_start_[c];
  }
  agents_.resize(agent_start_[count]);
  rows_.resize(row_start_[count]);
  cursor_.assign(agent_start_.begin(), agent_start_.end() - 1);
  for (std::size_t i = 0; i < agents; ++i)
    if (component_[i] != kNone) agents_[cursor_[component_[i]]++] = i;
  cursor_.assign(row_start_.begin(), row_start_.end() - 1);
  for (std::size_t r = 0; r < rows.size(); ++r) rows_[cursor_[component_[owner(rows[r])]]++] = r;
}

}  // namespace fleet
