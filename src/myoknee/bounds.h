// Bounds on the size of a run, checked before anything is allocated: a step, a window and the
// frames they make (`passive-flexion --step 1e-9` asked Eigen for a negative size; `comak --step
// 1e-9` grew past 2 GB before its first frame). A run's size is estimated from what the user asked
// for, and past a limit the run stops with a message naming the option and what would fit.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace myoknee {

/// The most frames (samples of a sweep, COMAK or EMG-assisted time steps, rows of a resampled
/// table) one run takes: 2,000,000 (33 min at 1 kHz; a COMAK frame takes milliseconds, so
/// more would run for days).
inline constexpr long kMaxRunFrames = 2'000'000;

/// The number of samples from `start` to `end` (both included) by `step`: 1 + floor((end − start)/step)
/// (plus round-off of 1e-9 of a step). Throws InputError naming `what` (the option, e.g. "--step")
/// when `step` is not a finite number > 0, start or end is not finite, end < start, or the count
/// exceeds `maxFrames`; the message gives the count asked for and the smallest step that fits.
long boundedStepCount(double start, double end, double step, const std::string& what, long maxFrames = kMaxRunFrames);

/// The times start, start + step, … up to `end` (the last clamped to `end`), as the commands'
/// frame loops make them (repeated addition, so the times equal the ones written before), after
/// boundedStepCount.
std::vector<double> boundedStepTimes(double start, double end, double step, const std::string& what, long maxFrames = kMaxRunFrames);

/// Throws InputError naming `what` when a run of `frames` frames at `bytesPerFrame` bytes each
/// (the outputs and workspace the run keeps for every frame) would need more than half the
/// machine's physical memory; the message gives the estimate and the memory.
void requireRunMemory(double frames, double bytesPerFrame, const std::string& what);

}  // namespace myoknee
