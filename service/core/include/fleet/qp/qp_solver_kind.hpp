#pragma once
// Which solver the safety filter uses per component of its QP.
#include <stdexcept>
#include <string>

namespace fleet {

enum class QpSolverKind {
  Auto,   ///< the certified fast path, Ipopt for large components and anything it cannot certify
  Ipopt,  ///< Ipopt for every component (the solver of record)
};

inline const char* to_string(QpSolverKind k) { return k == QpSolverKind::Auto ? "auto" : "ipopt"; }

/// "auto" or "ipopt"; throws std::invalid_argument naming the bad value otherwise.
inline QpSolverKind parse_qp_solver(const std::string& name) {
  if (name == "auto") return QpSolverKind::Auto;
  if (name == "ipopt") return QpSolverKind::Ipopt;
  throw std::invalid_argument("unknown QP solver '" + name + "' (expected auto or ipopt)");
}

}  // namespace fleet
