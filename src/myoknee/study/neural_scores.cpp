#include "myoknee/study/neural_scores.h"

namespace myoknee::study {

io::Table emgPerMuscle(const io::Table& envelopes, const io::EmgMap& map) {
  io::Table out = io::excitationsPerMuscle(map, envelopes);
  out.name = envelopes.name + " per muscle";
  return out;
}

NeuralSolutionScores scoreNeuralSolution(const NeuralSolutionTables& solution, const io::Table& emg,
                                         const std::vector<std::string>& momentLabels, const ScoreSettings& settings) {
  NeuralSolutionScores out;
  out.name = solution.name;
  std::vector<std::pair<std::string, std::string>> muscles, moments;
  for (const std::string& m : emg.labels)
    if (solution.excitation->column(m) >= 0) muscles.emplace_back(m, m);
  for (const std::string& l : momentLabels) moments.emplace_back(l, l);
  if (!muscles.empty()) out.emg = scoreColumns(*solution.excitation, emg, muscles, settings);
  if (!moments.empty()) out.moments = scoreColumns(*solution.muscleMoment, *solution.momentTarget, moments, settings);
  return out;
}

}  // namespace myoknee::study
