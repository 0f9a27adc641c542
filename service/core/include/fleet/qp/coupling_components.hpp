#pragma once
// The coupling graph of the safety-filter QP: agents are joined by a pair row.
// Objective and discs are separable per agent, so the QP splits into one
// independent problem per connected component; an agent that cannot move
// (alpha = 0, u = 0) joins nobody: its rows act on the other agent alone.
#include <cstdint>
#include <vector>

#include "fleet/qp/qp_problem.hpp"

namespace fleet {

class CouplingComponents {
 public:
  /// Groups `rows` (agent indices < `agents`) into components. movable[i] == 0 for
  /// agents that cannot move. Every row must name at least one movable agent.
  /// Components are ordered by their smallest agent; agents and rows of a component
  /// ascend. Allocation-free once the buffers have grown.
  void build(std::size_t agents, const std::vector<LinearRow>& rows, const std::vector<char>& movable);

  std::size_t size() const { return agent_start_.empty() ? 0 : agent_start_.size() - 1; }
  /// Agents of component c: agents_data()[agent_begin(c) .. agent_end(c)).
  std::size_t agent_begin(std::size_t c) const { return agent_start_[c]; }
  std::size_t agent_end(std::size_t c) const { return agent_start_[c + 1]; }
  std::size_t row_begin(std::size_t c) const { return row_start_[c]; }
  std::size_t row_end(std::size_t c) const { return row_start_[c + 1]; }
  std::size_t agent(std::size_t k) const { return agents_[k]; }
  std::size_t row(std::size_t k) const { return rows_[k]; }
  std::size_t agent_count(std::size_t c) const { return agent_end(c) - agent_begin(c); }
  /// Component of a movable agent that has a row, else SIZE_MAX.
  std::size_t component_of(std::size_t agent) const { return component_[agent]; }

 private:
  std::size_t find(std::size_t x);

  std::vector<std::size_t> parent_, component_;
  std::vector<std::size_t> agent_start_, row_start_, agents_, rows_, cursor_;
};

}  // namespace fleet
