// OpenSim 4's preprocessing of a coordinates file in InverseDynamicsTool::run (and in the tools
// built the same way), reproduced step by step.
//
// What OpenSim does (facts, from opensim-core OpenSim/Tools/InverseDynamicsTool.cpp,
// OpenSim/Common/Storage.cpp, Signal.cpp, GCVSplineSet.cpp):
//  1. If lowpass_cutoff_frequency >= 0 (the default -1 means no filtering):
//     a. Storage::pad(getSize()/2): the time column and every data column are padded with
//        n/2 (integer division) points at each end by Signal::Pad, which reflects AND negates
//        about the end sample (odd, point reflection), preserving value and slope:
//          s[-k] = 2 s[0] - s[k],  s[n-1+k] = 2 s[n-1] - s[n-1-k],  k = 1..pad.
//        The times are padded the same way, so uniform times stay uniform.
//     b. Storage::lowpassIIR(fc): T = the smallest time step; if the mean step exceeds it by more
//        than SimTK::Eps (2.2e-16) the storage is first resampled at T with degree-5 GCV splines
//        (Storage::resample: samples t0, t0+T, ... accumulated by repeated addition while
//        t <= t_last). Fewer than 4 rows: error, no filtering. Then Signal::LowpassIIR per column.
//     c. Signal::LowpassIIR: if fc >= fs/2 it is set to 0.49 fs. A 3rd-order Butterworth
//        low-pass by the bilinear transform with prewarping, wa = tan(pi fc T):
//          numerator   a = wa^3/den * [1, 3, 3, 1]
//          denominator b = [1, (3wa^3+2wa^2-2wa-3)/den, (3wa^3-2wa^2-2wa+3)/den, (wa-1)(wa^2-wa+1)/den]
//          den = (wa+1)(wa^2+wa+1).
//        It runs forward, the output is reversed, run again and reversed back (zero phase,
//        6th order overall, gain 1/2 at fc). Each pass starts from rest-free initial conditions:
//        the first three outputs are copies of the first three inputs, and the recursion starts
//        at sample 3 using them as past outputs.
//  2. Coordinates in degrees are converted to radians (after filtering; both are linear).
//  3. GCVSplineSet(5, storage): one quintic GCVSpline per column through the (padded, filtered)
//     samples, error variance 0 (interpolating natural quintic spline, see gcv_spline.h).
//  4. q, u and udot at each output time are the spline's value, 1st and 2nd derivative
//     (InverseDynamicsSolver::solve with the FunctionSet). The output times are the storage's own
//     row times (after padding) from findIndex(max(first_time, time_range[0])) to
//     findIndex(min(last_time, time_range[1])), findIndex giving the last row at or before the
//     time. Resampled rows drift from the file's times by round-off (120 Hz times written with 8
//     decimals: dtMin = 0.00833333, so OpenSim's rows run -1.6e-7 … 0.79999952 s for a 0–0.8 s
//     file), and with a wide time_range the padded rows are solved and written too.
//     outputTimesLikeOpenSim gives the same rows, the range clamped to the file's own first and
//     last times (padded rows are extrapolation, never wanted).
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace myoknee::signal {

/// Signal::Pad: `pad` reflected-and-negated points before and after `s` (size n + 2 pad).
/// Throws InputError when pad < 0 or pad > n - 1 (OpenSim would read out of range).
std::vector<double> padLikeOpenSim(const std::vector<double>& s, int pad);

/// The coefficients of OpenSim's 3rd-order Butterworth low-pass (see above) for sample interval
/// T and cutoff fc (Hz), with fc clamped to 0.49/T when fc >= 0.5/T. a: numerator, b: denominator
/// (b[0] = 1), for y[i] = sum a_k x[i-k] - sum_{k>=1} b_k y[i-k].
struct Butterworth3 {
  std::array<double, 4> a{}, b{};
  double cutoff = 0.0;  ///< the cutoff actually used (Hz)
};
Butterworth3 butterworth3LikeOpenSim(double T, double fc);

/// Signal::LowpassIIR: the forward-backward 3rd-order Butterworth of OpenSim, with its start-up
/// (first three samples copied). Throws InputError when T <= 0 or fewer than 4 samples.
std::vector<double> lowpassIIRLikeOpenSim(const std::vector<double>& s, double T, double fc);

/// Coordinates, speeds and accelerations as OpenSim's InverseDynamicsTool derives them.
struct SplinedKinematics {
  Eigen::MatrixXd q, qdot, qddot;  ///< rows: requested times; columns: input columns
};

/// Steps 1, 3 and 4 above on `columns` (rows = samples at `time`, one column per coordinate,
/// already in the unit the caller wants, e.g. radians): pad + low-pass when cutoff >= 0 (pass -1
/// for none), a quintic GCV spline per column, evaluated at `at`. Throws InputError on bad input
/// (sizes, non-increasing time, fewer than 6 samples for the quintic spline).
SplinedKinematics splineKinematicsLikeOpenSim(const std::vector<double>& time, const Eigen::MatrixXd& columns,
                                              double cutoff, const std::vector<double>& at);

/// The padded (and, for non-uniform input, resampled) times and filtered columns that OpenSim
/// fits its splines to, for callers that need OpenSim's own output rows (step 4).
struct FilteredTable {
  std::vector<double> time;
  Eigen::MatrixXd columns;
};
FilteredTable padAndLowpassLikeOpenSim(const std::vector<double>& time, const Eigen::MatrixXd& columns, double cutoff);

/// Throws InputError (naming `source`, the file the samples come from) unless `cutoff` is negative
/// (no filter) or a finite cut-off > 0 below the Nyquist frequency of samples at `time` (half the
/// rate of its smallest step). OpenSim clamps a cut-off at or above Nyquist to 0.49 fs without a
/// word (butterworth3LikeOpenSim keeps that for OpenSim's own files); myoknee's runs refuse it, as
/// they refuse NaN and 0 Hz (which would filter the signal away). With a filter, non-uniform times
/// whose smallest step would make OpenSim's resampling larger than a run takes (bounds.h) are refused too.
void requireLowpassCutoff(double cutoff, const std::vector<double>& time, const std::string& source = "");

/// The row times of the storage that OpenSim fits its splines to (step 1, times only): `time`
/// itself without filtering (cutoff < 0), else the padded and, for non-uniform steps, resampled
/// times. Throws InputError as padAndLowpassLikeOpenSim.
std::vector<double> filteredTimesLikeOpenSim(const std::vector<double>& time, double cutoff);

/// The times OpenSim's tools solve (step 4) for coordinates sampled at `time`: the rows of
/// filteredTimesLikeOpenSim from findIndex(max(start, time.front())) to findIndex(min(end,
/// time.back())). Empty when [start, end] does not meet [time.front(), time.back()].
std::vector<double> outputTimesLikeOpenSim(const std::vector<double>& time, double cutoff, double start, double end);

}  // namespace myoknee::signal
