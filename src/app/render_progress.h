#pragma once
// Progress of `mimic render`: what a person at a terminal, a log file and a program each want.
//  - tty: one line on stdout, rewritten in place ("\r" + erase to end of line): frame,
//    position, percentage, frames per second and the estimated time left; a newline at the end.
//  - lines: one line per frame on stdout (frame, file, milliseconds, per stage too), for
//    logs and render-farm task output.
//  - json: one JSON object per line on stdout: {"event": "frame", "frame", "index", "total",
//    "file", "status" ("ok", "failed" or "skipped"), "seconds", "simulation", "bulge",
//    "normals", "draw", "read_back", "write" (all in seconds), "warmup_frames", "unstable"} (and
//    "error" for a failed frame), then {"event": "done", "frames", "rendered", "skipped", "failed"
//    (the frame numbers), "seconds", "fps"}.
// A failed frame is also reported on stderr in every mode ("mimic render: frame 12: ..."), so a
// scheduler's error log holds it. Auto is tty when stdout is a terminal, lines otherwise.

#include <chrono>
#include <ostream>
#include <string>
#include <vector>

namespace mimic::app {

enum class ProgressMode { Auto, Tty, Lines, Json };

// "auto", "tty", "lines", "json"; false for anything else.
bool parseProgressMode(const std::string& text, ProgressMode* mode);
// Auto becomes Tty or Lines, by whether stdout is a terminal.
ProgressMode resolveProgressMode(ProgressMode mode);

enum class FrameStatus { Ok, Failed, Skipped };

struct FrameReport {
  int frame = 0;
  std::string file;
  FrameStatus status = FrameStatus::Ok;
  std::string error;     // for a failed frame
  double seconds = 0.0;  // wall clock, the whole frame
  // Per stage, rendered frames only (ShotFrameTimings).
  double simulation = 0.0, bulge = 0.0, normals = 0.0, draw = 0.0, readBack = 0.0, write = 0.0;
  int warmupFrames = 0;
  bool unstable = false;
};

class RenderProgress {
 public:
  RenderProgress(ProgressMode mode, size_t totalFrames, std::ostream& out);
  void report(const FrameReport& frame);
  // Prints the summary; returns the failed frames.
  const std::vector<int>& finish();

 private:
  void printTty(const FrameReport& frame);
  void printLine(const FrameReport& frame);
  void printJson(const FrameReport& frame);
  double elapsed() const;

  ProgressMode mode_;
  size_t total_;
  std::ostream& out_;
  std::chrono::steady_clock::time_point start_;
  size_t done_ = 0, rendered_ = 0, skipped_ = 0;
  std::vector<int> failed_;
  bool ttyLineOpen_ = false;
};

}  // namespace mimic::app
