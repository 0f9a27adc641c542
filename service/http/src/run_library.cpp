#include "fleet/http/run_library.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace fleet::http {
namespace fs = std::filesystem;

namespace {

// A trajectory CSV (fleet/report/trajectory_csv.hpp), not another CSV of the directory.
bool is_trajectory(const fs::path& p) {
  std::ifstream in(p);
  std::string header;
  std::getline(in, header);
  return header.rfind("t,agent,x,y,", 0) == 0;
}

}  // namespace

bool RunLibrary::plain_name(const std::string& name) {
  if (name.empty() || name.size() > 128 || name.front() == '.') return false;
  return std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '.' || c == '-';
  });
}

std::vector<std::string> RunLibrary::names() const {
  std::vector<std::string> out;
  std::error_code ec;
  if (dir_.empty() || !fs::is_directory(dir_, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    const fs::path& p = e.path();
    if (p.extension() == ".csv" && e.is_regular_file(ec) && plain_name(p.stem().string()) && is_trajectory(p))
      out.push_back(p.stem().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::optional<std::string> RunLibrary::read(const std::string& name, const char* suffix) const {
  if (dir_.empty() || !plain_name(name)) return std::nullopt;
  std::ifstream in(fs::path(dir_) / (name + suffix), std::ios::binary);
  if (!in) return std::nullopt;
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::optional<std::string> RunLibrary::trajectory(const std::string& name) const { return read(name, ".csv"); }
std::optional<std::string> RunLibrary::world(const std::string& name) const { return read(name, "_world.json"); }

}  // namespace fleet::http
