#include "render_progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "command.h"

namespace mimic::app {

namespace {

using Json = nlohmann::ordered_json;

const char* statusName(FrameStatus s) {
  switch (s) {
    case FrameStatus::Ok:
      return "ok";
    case FrameStatus::Failed:
      return "failed";
    case FrameStatus::Skipped:
      return "skipped";
  }
  return "?";
}

std::string fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

// "1:02:03" or "2:03".
std::string clock(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buffer[32];
  if (s >= 3600)
    std::snprintf(buffer, sizeof buffer, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(buffer, sizeof buffer, "%ld:%02ld", s / 60, s % 60);
  return buffer;
}

}  // namespace

bool parseProgressMode(const std::string& text, ProgressMode* mode) {
  if (text == "auto")
    *mode = ProgressMode::Auto;
  else if (text == "tty")
    *mode = ProgressMode::Tty;
  else if (text == "lines")
    *mode = ProgressMode::Lines;
  else if (text == "json")
    *mode = ProgressMode::Json;
  else
    return false;
  return true;
}

ProgressMode resolveProgressMode(ProgressMode mode) {
  if (mode != ProgressMode::Auto) return mode;
  return isatty(STDOUT_FILENO) ? ProgressMode::Tty : ProgressMode::Lines;
}

RenderProgress::RenderProgress(ProgressMode mode, size_t totalFrames, std::ostream& out)
    : mode_(resolveProgressMode(mode)),
      total_(totalFrames),
      out_(out),
      start_(std::chrono::steady_clock::now()) {}

double RenderProgress::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void RenderProgress::report(const FrameReport& frame) {
  ++done_;
  if (frame.status == FrameStatus::Ok) ++rendered_;
  if (frame.status == FrameStatus::Skipped) ++skipped_;
  if (frame.status == FrameStatus::Failed) {
    failed_.push_back(frame.frame);
    if (ttyLineOpen_) {  // the error goes on a line of its own, the progress line below it
      out_ << "\r\x1b[K" << std::flush;
      ttyLineOpen_ = false;
    }
    fail("render", "frame " + std::to_string(frame.frame) + ": " + frame.error);
  }
  switch (mode_) {
    case ProgressMode::Tty:
      printTty(frame);
      break;
    case ProgressMode::Json:
      printJson(frame);
      break;
    default:
      printLine(frame);
      break;
  }
}

void RenderProgress::printTty(const FrameReport& frame) {
  const double t = elapsed();
  const double fps = t > 0.0 ? double(done_) / t : 0.0;
  const double eta = done_ > 0 ? t / double(done_) * double(total_ - done_) : 0.0;
  out_ << "\r\x1b[Kframe " << frame.frame << "  " << done_ << "/" << total_ << "  "
       << fixed(100.0 * double(done_) / double(total_), 0) << "%  " << fixed(fps, 2) << " fps  ETA "
       << clock(eta) << "  " << frame.file << std::flush;
  ttyLineOpen_ = true;
}

void RenderProgress::printLine(const FrameReport& frame) {
  if (frame.status == FrameStatus::Failed) return;  // on stderr already
  out_ << "frame " << frame.frame << " [" << done_ << "/" << total_ << "] " << frame.file;
  if (frame.status == FrameStatus::Skipped) {
    out_ << " exists, skipped\n";
    return;
  }
  // Milliseconds: a bulge pass takes a fraction of one.
  const auto ms = [](double seconds) { return fixed(1e3 * seconds, 1); };
  out_ << " " << ms(frame.seconds) << " ms (simulation " << ms(frame.simulation) << ", bulge "
       << ms(frame.bulge) << ", normals " << ms(frame.normals) << ", draw " << ms(frame.draw)
       << ", read-back " << ms(frame.readBack) << ", write " << ms(frame.write) << ")";
  if (frame.warmupFrames > 0) out_ << ", " << frame.warmupFrames << " warm-up frames";
  if (frame.unstable) out_ << ", UNSTABLE simulation (substep limit hit)";
  out_ << "\n" << std::flush;
}

void RenderProgress::printJson(const FrameReport& frame) {
  const FrameReport& t = frame;
  Json j{{"event", "frame"},
         {"frame", frame.frame},
         {"index", done_ - 1},
         {"total", total_},
         {"file", frame.file},
         {"status", statusName(frame.status)},
         {"seconds", frame.seconds},
         {"simulation", t.simulation},
         {"bulge", t.bulge},
         {"normals", t.normals},
         {"draw", t.draw},
         {"read_back", t.readBack},
         {"write", t.write},
         {"warmup_frames", frame.warmupFrames},
         {"unstable", frame.unstable}};
  if (frame.status == FrameStatus::Failed) j["error"] = frame.error;
  out_ << j.dump() << "\n" << std::flush;
}

const std::vector<int>& RenderProgress::finish() {
  const double t = elapsed();
  const double fps = t > 0.0 ? double(rendered_) / t : 0.0;
  if (mode_ == ProgressMode::Json) {
    out_ << Json{{"event", "done"},     {"frames", total_},  {"rendered", rendered_},
                 {"skipped", skipped_}, {"failed", failed_}, {"seconds", t},
                 {"fps", fps}}
                .dump()
         << "\n";
  } else {
    if (ttyLineOpen_) out_ << "\n";
    out_ << "rendered " << rendered_ << " of " << total_ << " frames";
    if (skipped_ > 0) out_ << " (" << skipped_ << " skipped: they exist)";
    out_ << " in " << fixed(t, 2) << " s, " << fixed(fps, 2) << " fps\n";
  }
  out_ << std::flush;
  if (!failed_.empty()) {
    std::ostringstream list;
    for (size_t i = 0; i < failed_.size(); ++i) list << (i ? ", " : "") << failed_[i];
    fail("render", std::to_string(failed_.size()) + " of " + std::to_string(total_) +
                       " frames failed: " + list.str());
  }
  return failed_;
}

}  // namespace mimic::app
