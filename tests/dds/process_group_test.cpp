// ProcessGroup's logs: a rerun into the same directory starts them empty; a process
// restarted within one group appends to its predecessor's log. No DDS.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "process_group.hpp"

namespace fleet {
namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ProcessGroup, ALogStartsEmptyInEachGroupAndARestartAppends) {
  const std::string dir = std::filesystem::temp_directory_path() / ("pg_log_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string log = dir + "/child.log";
  {
    ProcessGroup g;
    EXPECT_EQ(g.wait(g.spawn({"/bin/sh", "-c", "echo first"}, log), 10.0), 0);
    EXPECT_EQ(g.wait(g.spawn({"/bin/sh", "-c", "echo restarted"}, log), 10.0), 0);
  }
  EXPECT_EQ(read_all(log), "first\nrestarted\n");
  {
    ProcessGroup rerun;  // the next run into the same directory
    EXPECT_EQ(rerun.wait(rerun.spawn({"/bin/sh", "-c", "echo rerun"}, log), 10.0), 0);
  }
  EXPECT_EQ(read_all(log), "rerun\n");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fleet
