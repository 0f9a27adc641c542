#include "fleet/dds/teardown_guard.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

namespace fleet::dds {

TeardownGuard::TeardownGuard(std::string program, double seconds, int exit_code) {
  // A longer bound for a diagnosis (attaching gdb to a teardown that hangs).
  if (const char* e = std::getenv("FLEET_TEARDOWN_SECONDS"); e && std::atof(e) > 0.0) seconds = std::atof(e);
  std::fflush(stdout);
  std::fflush(stderr);
  watch_ = std::thread([this, program = std::move(program), seconds, exit_code] {
    std::unique_lock<std::mutex> lock(mutex_);
    if (done_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return finished_; })) return;
    std::fprintf(stderr,
                 "%s: DDS teardown did not finish within %.0f s (Fast DDS 2.9: a deadlock, upstream issue 6502, "
                 "or a large writer history released one sample at a time); everything was written before it; "
                 "exiting with %d\n",
                 program.c_str(), seconds, exit_code);
    std::fflush(stdout);
    std::fflush(stderr);
    _exit(exit_code);
  });
}

TeardownGuard::~TeardownGuard() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finished_ = true;
  }
  done_.notify_all();
  watch_.join();
}

}  // namespace fleet::dds
