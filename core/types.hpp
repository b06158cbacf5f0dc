// Basic value types shared by the whole core: 3-vectors in body axes, the
// five-component conserved state, 5x5 blocks for the implicit operator.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <numbers>
#include <stdexcept>
#include <string>

namespace wr {

using Vec3 = Eigen::Vector3d;
using State = Eigen::Matrix<double, 5, 1>;  // [rho, rho u, rho v, rho w, rho E], inertial u in body axes
using Block = Eigen::Matrix<double, 5, 5>;

inline constexpr double kPi = std::numbers::pi;
inline double deg2rad(double deg) { return deg * kPi / 180.0; }
inline double rad2deg(double rad) { return rad * 180.0 / kPi; }

/// A user-facing input error: names the key and the offending value, on one line
/// (control characters of the value, such as a newline, are shown escaped).
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& key, const std::string& what)
      : std::runtime_error(one_line(key + ": " + what)), key_(key) {}
  static std::string one_line(const std::string& s) {
    std::string out;
    for (char c : s) {
      if (c == '\n') out += "\\n";
      else if (c == '\r') out += "\\r";
      else if (c == '\t') out += ' ';
      else if (static_cast<unsigned char>(c) < 0x20) out += '?';
      else out += c;
    }
    return out;
  }
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

/// A file or folder could not be read or written: names the path and the system's
/// reason ("No space left on device"); the command exits 2, as for other bad input.
class FileError : public std::runtime_error {
 public:
  FileError(const std::string& path, const std::string& reason) : std::runtime_error(path + ": " + reason) {}
};

/// A signal (SIGINT, SIGTERM) stopped a run or a study after it saved what it had.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The flow left the physical state space (NaN, negative density or pressure).
class DivergenceError : public std::runtime_error {
 public:
  DivergenceError(const std::string& what, long step, double residual)
      : std::runtime_error(what), step_(step), residual_(residual) {}
  long step() const { return step_; }
  double residual() const { return residual_; }

 private:
  long step_;
  double residual_;
};

}  // namespace wr
