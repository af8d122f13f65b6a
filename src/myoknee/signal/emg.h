// EMG → muscle excitations, per channel (the pre-processing CEINMS expects done outside it;
// specs/ceinms.md §1; Lloyd & Besier 2003):
//  1. band-pass Butterworth 30–300 Hz (prototype order 4 by default: 8 poles), zero-phase;
//  2. notch at 50 Hz (60 Hz selectable, 0 = none; Q = 30 by default), zero-phase;
//  3. full-wave rectification |x|;
//  4. low-pass Butterworth 6 Hz (order 4 by default), zero-phase: the linear envelope;
//  5. normalisation by the per-channel maximum of the envelopes over the trial and the given
//     MVC recordings (each processed by steps 1–4 at its own sampling rate);
//  6. linear interpolation of the normalised envelope at the requested (kinematic) times;
//  7. the channel → muscle map: each mapped muscle receives its channel's excitation.
// Every zero-phase stage is scipy.signal.sosfiltfilt with SciPy's default odd padding
// (signal/filtfilt.h); the whole chain equals SciPy's to rounding (tests/fixtures/emg_reference.py).
// With input that is already envelopes (raw = false) steps 1–4 are skipped.
//
// Normalised values are clamped to [0, 1] by default (EmgSettings::clamp): an excitation outside
// that range has no meaning, and it does occur — a normalisation by the MVC recordings alone can
// exceed 1, and the zero-phase low-pass of a rectified signal undershoots 0 near bursts and at the
// ends (SciPy's odd padding reflects a near-zero first sample to negative values: −0.27 of the
// maximum at the first sample of ps ss1's peroneus). Every clamped channel is reported in the
// warnings (count and extreme); clamp = false keeps the values as computed.
#pragma once

#include "myoknee/io/emg_map.h"
#include "myoknee/signal/filtfilt.h"
#include "myoknee/table.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace myoknee::signal {

struct EmgSettings {
  bool raw = true;                 ///< false: the input is already envelopes (skip steps 1–4)
  double bandLow = 30.0, bandHigh = 300.0;  ///< band-pass edges (Hz)
  int bandOrder = 4;               ///< prototype order of the band-pass (2 x order poles)
  double notch = 50.0;             ///< notch frequency (Hz); 0: no notch
  double notchQ = 30.0;            ///< notch quality factor f0 / bandwidth
  double lowpass = 6.0;            ///< envelope cutoff (Hz)
  int lowpassOrder = 4;            ///< envelope low-pass order
  bool trialInMaximum = true;      ///< the trial's own envelope takes part in the maximum
  bool clamp = true;               ///< clamp normalised excitations to [0, 1] (reported per channel)
};

/// The zero-phase filters of steps 1, 2 and 4 designed for one sampling rate fs (Hz).
/// Throws InputError when an edge is not below fs/2 (e.g. a 300 Hz band on 120 Hz data).
class EmgFilterBank {
 public:
  EmgFilterBank(const EmgSettings& settings, double fs);
  /// Steps 1–4 on x[0..n) into out[0..n) (out may equal x). `work` is reused between calls, so
  /// nothing is allocated once it has grown to the longest channel. Throws InputError when n is
  /// shorter than the padding of a filter needs.
  void envelope(const double* x, int n, double* out, std::vector<double>& work) const;
  /// Fewest samples the chain accepts.
  int minLength() const;

 private:
  ZeroPhaseFilter band_, notch_, low_;
  bool hasNotch_ = false;
};

/// The sampling rate of a uniformly sampled table (Hz). Throws InputError naming the file and
/// the first row whose time is off the uniform grid by more than 0.1 % of a step.
double uniformSamplingRate(const Table& table);

/// Envelopes of `channels` of `emg` (rows: samples; columns: channels in the given order); a
/// copy of the columns when settings.raw is false. Throws InputError naming the file and the
/// channel when a channel is missing, and the file, channel and time of a NaN sample.
Eigen::MatrixXd calcEnvelopes(const Table& emg, const std::vector<std::string>& channels, const EmgSettings& settings);

/// Linear interpolation of each column (sampled at the increasing `time`) at the increasing
/// times `at`. Throws InputError naming `source` when a time of `at` lies outside
/// [time.front(), time.back()] by more than 1e-6 s (times within that tolerance are clamped).
Eigen::MatrixXd resampleLinear(const std::vector<double>& time, const Eigen::MatrixXd& columns,
                               const std::vector<double>& at, const std::string& source);

/// What calcExcitations produced, with what the user should see.
struct EmgExcitations {
  Table excitations;                 ///< time + one column per mapped muscle (map order)
  std::vector<std::string> channels;     ///< the mapped channels, in map order
  std::vector<double> maxima;            ///< their normalisation maxima (units of the input)
  std::vector<std::string> maximumFrom;  ///< file in which each maximum occurred
  std::vector<std::string> musclesWithoutEmg;  ///< model muscles absent from the map (model order)
  std::vector<std::string> warnings;     ///< values above 1 or below 0, per channel
  double largest = 0.0, smallest = 0.0;  ///< extreme normalised values written
};

/// Steps 1–7. `mvc`: further recordings for the maxima (may be empty). `modelMuscles`: the
/// model's muscle names, or empty to skip the model checks; a mapped muscle not in a given model
/// is an InputError naming the map file and line. `times`: the output times, or null for the
/// EMG's own. Errors (no output): a mapped channel missing from a recording, NaN samples,
/// non-uniform sampling of raw EMG, requested times outside the trial, a zero maximum.
EmgExcitations calcExcitations(const Table& trial, const std::vector<Table>& mvc, const io::EmgMap& map,
                               const std::vector<std::string>& modelMuscles, const std::vector<double>* times,
                               const EmgSettings& settings);

}  // namespace myoknee::signal
