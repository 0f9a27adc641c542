// fleet_ctl watch: status and diagnostics changes as they come, redrawn as a table on
// a terminal, one JSON object per line otherwise.
#include <unistd.h>

#include <chrono>
#include <iostream>

#include "ctl_commands.hpp"
#include "ctl_format.hpp"

namespace fleet::ctl {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// A terminal is redrawn at most this often (s): a lockstep daemon changes faster.
constexpr double kRedrawPeriod = 0.2;

class Watch {
 public:
  Watch(FleetView& view, const WatchArgs& args, bool terminal) : view_(view), args_(args), terminal_(terminal) {}

  /// One round: takes what arrived, prints it; false once --count lines are out.
  bool step() {
    view_.wait(0.05);
    view_.take_states();
    for (const std::string& id : view_.take_statuses()) emit(status_json(*view_.agents().at(id).status));
    if (view_.take_diagnostics() && since(last_diag_) >= args_.interval) {
      last_diag_ = Clock::now();
      emit(diagnostics_json(*view_.diagnostics()));
    }
    if (view_.daemon_present() != present_) {
      present_ = !present_;
      emit(daemon_json(present_));
    }
    if (terminal_ && dirty_ && since(last_draw_) >= kRedrawPeriod) draw();
    return args_.count == 0 || shown_ < args_.count;
  }

 private:
  void emit(const std::string& json_line) {
    if (terminal_) {
      dirty_ = true;
      return;
    }
    if (args_.count && shown_ >= args_.count) return;
    std::cout << json_line << std::endl;  // flushed: a pipe's reader sees each change at once
    ++shown_;
  }

  void draw() {
    std::cout << "\x1b[H\x1b[2J" << "fleet_ctl watch: daemon " << (present_ ? "present" : "GONE")
              << " (Ctrl-C to quit)\n\n"
              << agents_table(view_.agents(), true) << "\n"
              << (view_.diagnostics() ? diagnostics_text(*view_.diagnostics()) : std::string("no diagnostics yet"))
              << std::endl;
    dirty_ = false;
    last_draw_ = Clock::now();
    ++shown_;
  }

  FleetView& view_;
  const WatchArgs& args_;
  const bool terminal_;
  bool present_ = true;  // watching starts once the daemon is found
  bool dirty_ = true;
  std::uint64_t shown_ = 0;
  Clock::time_point last_diag_{}, last_draw_{};
};
}  // namespace

int run_watch(const CtlOptions& o, const WatchArgs& w, const std::atomic<bool>& stop) {
  return with_view(o, stop, [&](FleetView& view) {
    if (!found_daemon(view, o)) return kExitNoAnswer;
    Watch watch(view, w, !w.json && isatty(STDOUT_FILENO));
    while (!stop && watch.step()) {
    }
    return kExitOk;
  });
}

}  // namespace fleet::ctl
