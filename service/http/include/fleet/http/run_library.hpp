#pragma once
// Recorded runs to replay in the web view: the trajectory CSVs that fleet_sim run
// and fleet_launch write into a directory (NAME.csv), each with its world beside
// it (NAME_world.json) when the tool wrote one. Only plain names are served:
// nothing outside the directory can be reached.
#include <optional>
#include <string>
#include <vector>

namespace fleet::http {

class RunLibrary {
 public:
  /// `dir` empty: no runs.
  explicit RunLibrary(std::string dir) : dir_(std::move(dir)) {}

  /// The runs, sorted: NAME for every trajectory CSV NAME.csv in the directory.
  std::vector<std::string> names() const;
  /// The text of NAME.csv / NAME_world.json, if NAME is a plain name and the file exists.
  std::optional<std::string> trajectory(const std::string& name) const;
  std::optional<std::string> world(const std::string& name) const;

  /// 1-128 characters of [A-Za-z0-9_.-], not starting with a dot.
  static bool plain_name(const std::string& name);

 private:
  std::optional<std::string> read(const std::string& name, const char* suffix) const;
  std::string dir_;
};

}  // namespace fleet::http
