#include "progress.h"

#include <fmt/format.h>
#include <iostream>
#include <unistd.h>

namespace isusim::cli {

Progress::Progress(std::string label, std::string unit, bool quiet)
    : label_(std::move(label)), unit_(std::move(unit)), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}

void Progress::operator()(std::size_t done, std::size_t total, const std::string& note) {
  if (quiet_ || total == 0) return;
  std::lock_guard lock(mu_);
  const long percent = static_cast<long>(100 * done / total);
  if (tty_) {
    const int width = 40;
    const int filled = static_cast<int>(width * done / total);
    std::cerr << fmt::format("\r{} [{:<{}}] {}/{} {}{}", label_, std::string(static_cast<std::size_t>(filled), '#'),
                             width, done, total, unit_, note.empty() ? "" : "  " + note)
              << std::flush;
    drawn_ = true;
    return;
  }
  if (total > 100 && percent == last_percent_ && done != total) return;
  last_percent_ = percent;
  std::cerr << fmt::format("{}: {}/{} {} ({}%){}\n", label_, done, total, unit_, percent,
                           note.empty() ? "" : ", " + note)
            << std::flush;
}

void Progress::finish() {
  std::lock_guard lock(mu_);
  if (tty_ && drawn_ && !quiet_) std::cerr << "\n" << std::flush;
  drawn_ = false;
}

}  // namespace isusim::cli
