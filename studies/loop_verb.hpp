// `wingrock loop`: linear analysis of the feedback law on the reduced model
// (fitting/closed_loop.hpp): closed-loop eigenvalues, the root locus against a gain,
// the loop's frequency response, gain, phase and delay margins.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace wr::study {

struct LoopCommand {
  std::filesystem::path study;  // dynamics, flap mass and the feedback law ([flaps] law = "feedback")
  std::filesystem::path model;  // model.json of `wingrock fit` (a1.., f1..) or reduced_model.json of `tune`
  std::vector<std::string> sets;
  std::filesystem::path out;
  std::string locus = "gain";  // gain (all gains scaled), kp, kd or ki
  double locus_max = 3.0;      // the locus runs the multiplier (or the gain) over [0, max] ... [-max, max] for one gain
};

/// Writes summary.json, root_locus.csv/png and loop_gain.csv/bode.png into `out`.
std::string run_loop(const LoopCommand& c);

}  // namespace wr::study
