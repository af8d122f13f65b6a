#include "myoknee/bounds.h"

#include "myoknee/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <unistd.h>

namespace myoknee {

long boundedStepCount(double start, double end, double step, const std::string& what, long maxFrames) {
  if (!std::isfinite(step) || !(step > 0)) throw InputError(fmt::format("{} {}: expected a finite step > 0", what, step));
  if (!std::isfinite(start) || !std::isfinite(end)) throw InputError(fmt::format("{}: the range {} … {} is not finite", what, start, end));
  if (end < start) throw InputError(fmt::format("{}: the range {} … {} runs backwards", what, start, end));
  const double count = std::floor((end - start) / step + 1e-9) + 1;
  if (!(count <= static_cast<double>(maxFrames)))
    throw InputError(fmt::format("{} {:g}: {:.4g} frames from {:g} to {:g}, more than the {} a run takes (a step of at least {:.3g})", what,
                                 step, count, start, end, maxFrames, (end - start) / static_cast<double>(maxFrames - 1)));
  return static_cast<long>(count);
}

std::vector<double> boundedStepTimes(double start, double end, double step, const std::string& what, long maxFrames) {
  const long n = boundedStepCount(start, end, step, what, maxFrames);
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(n) + 1);
  for (double t = start; t <= end + 1e-9; t += step) times.push_back(std::min(t, end));
  return times;
}

void requireRunMemory(double frames, double bytesPerFrame, const std::string& what) {
  const double pages = static_cast<double>(::sysconf(_SC_PHYS_PAGES)), pageSize = static_cast<double>(::sysconf(_SC_PAGESIZE));
  const double memory = pages > 0 && pageSize > 0 ? pages * pageSize : 8e9;
  const double need = frames * bytesPerFrame;
  if (need > 0.5 * memory)
    throw InputError(fmt::format("{}: {:.4g} frames would need about {:.1f} GB, more than half this machine's {:.1f} GB", what, frames,
                                 need / 1e9, memory / 1e9));
}

}  // namespace myoknee
