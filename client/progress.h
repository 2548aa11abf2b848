// Terminal output shared by `blendsim run` and `blendsim watch`: durations and the progress
// line (a bar redrawn in place on a terminal, a line every 5 s otherwise).
#ifndef BLENDSIM_CLIENT_PROGRESS_H_
#define BLENDSIM_CLIENT_PROGRESS_H_

#include <chrono>
#include <string>

#include "blendsim/v1/results.pb.h"

namespace blendsim::client {

// "42s", "3m07s", "2h05m"; "-" for a negative or non-finite value.
std::string FormatDuration(double seconds);

// What a progress line says after the bar: the placement while filling, else simulated time,
// ETA and speed.
std::string DescribeProgress(const v1::Progress& p);

class ProgressLine {
 public:
  ProgressLine();
  ~ProgressLine() { EndLine(); }
  void Show(const v1::Progress& p);
  // Ends a line redrawn in place, so that other output starts on a line of its own.
  void EndLine();
  void Line(const std::string& text);  // a line of its own on stderr

 private:
  bool tty_;
  bool open_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace blendsim::client

#endif  // BLENDSIM_CLIENT_PROGRESS_H_
