#pragma once
// Exit codes shared by fleet_scenario, fleet_sim, fleet_experiments and
// fleet_launch (docs/scenario-format.md, "Exit codes"), and the last-resort
// handler each tool's main() ends with: no exception leaves a tool as an abort.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <new>
#include <optional>

#include "fleet/scenario/scenario_error.hpp"

namespace fleet::tools {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInvalidInput = 1;  ///< a scenario refused, a file unreadable or unwritable
inline constexpr int kExitUsage = 2;         ///< bad command line
inline constexpr int kExitRunFailed = 3;     ///< the run ended with agents not at goal, or collisions
inline constexpr int kExitInternal = 4;      ///< an unexpected error (out of memory, a bug)

/// Parses the command line; on --help returns kExitOk, on a bad command line prints
/// CLI11's message and returns kExitUsage (CLI11's own codes are 100 and up).
inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  return std::nullopt;
}

/// Call from a catch (...) block: names the exception and returns the exit code.
inline int exit_code_of_current_exception(const char* tool) noexcept {
  try {
    throw;
  } catch (const ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return kExitInvalidInput;
  } catch (const std::bad_alloc&) {
    std::cerr << tool << ": out of memory\n";
  } catch (const std::exception& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << tool << ": error: unknown exception\n";
  }
  return kExitInternal;
}

}  // namespace fleet::tools
