// A study: the typed options of every module, parsed once from a TOML study file
// (design.md section 5) plus `--set section.key=value` overrides.  Unknown
// sections or keys, wrong types and out-of-range values are InputErrors that
// name the key and the value.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/dynamics/flap_law.hpp"
#include "core/dynamics/roll_dynamics.hpp"
#include "core/flow/solver.hpp"

namespace wr::study {

enum class MotionKind { fixed, roll_rate, forced_roll, free_roll };

struct MotionOptions {
  MotionKind kind = MotionKind::fixed;
  double theta_deg = 0.0;     // fixed roll angle
  double roll_rate = 0.0;     // rad per unit time (roll-rate)
  double amplitude_deg = 0.0; // forced-roll: theta = A sin(frequency t)
  double frequency = 0.0;     // rad per unit time
  void validate() const;
  /// Prescribed roll state and acceleration at time t.
  RollState at(double t, double* acceleration = nullptr) const;
};

/// Free-to-roll dynamics (Eq. 16) and its coupling with the flow.
struct DynamicsOptions {
  RollDynamics roll;
  double theta0_deg = 0.0;
  double theta_dot0_deg = 0.0;  // degrees per unit time
  std::string coupling = "paper";  // "paper" or "subiterated" (core/coupling/march.hpp)
  void validate() const;
};

struct TimeOptions {
  double dt = 0.0025;
  double t_end = 1.0;
  void validate(bool steady) const;
};

/// Leading-edge flaps (design.md 3.5-3.6).
struct FlapStudyOptions {
  bool enabled = false;
  DeformationOptions deformation;  // hinge_fraction, mesh_reynolds
  FlapLaw law;                     // amplitude (rad), frequency, t0, tau, decay
  FlapModel model = FlapModel::linear;
  double trigger_after = -1.0;     // >= 0: start at the first C_r sign change after this time
  bool mass_set = false;
  WingFlapProperties mass;         // settable; else the uniform plate
  void validate(double t_end) const;
};

/// A kick of the free-rolling body at time t (Fig. 5's check of stability).
struct DisturbanceOptions {
  double t = -1.0;  // < 0: none
  double theta_deg = 0.0;
  double theta_dot_deg = 0.0;
};

struct OutputOptions {
  std::vector<double> checkpoints;  // times; files in DIR/checkpoints/
  std::vector<double> snapshots;    // times of surface-Cp / crossflow snapshots
  bool plots = true;
  bool vtk = true;
};

struct Study {
  std::string name;          // file stem
  std::string mode = "conical";
  GeometryOptions geometry;
  FlowConditions flow;
  GridOptions grid;
  SolverOptions solver;
  MotionOptions motion;
  DynamicsOptions dynamics;
  TimeOptions time;
  ReferenceValues reference;
  bool reference_area_set = false;
  double perturbation = 0.0;  // antisymmetric seed of the initial field
  DisturbanceOptions disturbance;
  FlapStudyOptions flaps;
  OutputOptions output;
  void validate() const;
};

/// Parses a study file; `overrides` are "section.key=value" strings.
Study load(const std::filesystem::path& file, const std::vector<std::string>& overrides);
/// Parses study text (tests).
Study parse(const std::string& text, const std::string& name, const std::vector<std::string>& overrides);

}  // namespace wr::study
