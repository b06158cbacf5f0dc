#include "optim/remote.hpp"

#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "optim/tuning_study.hpp"

namespace wr::optim {

namespace {

// Bytes out: fixed-width integers and doubles by their bits, strings by length.
class Writer {
 public:
  void u64(std::uint64_t v) { raw(&v, sizeof v); }
  void f64(double v) { raw(&v, sizeof v); }
  void text(const std::string& s) {
    u64(s.size());
    bytes_.append(s);
  }
  void column(const std::vector<double>& c) {
    u64(c.size());
    if (!c.empty()) raw(c.data(), c.size() * sizeof(double));
  }
  std::string take() { return std::move(bytes_); }

 private:
  void raw(const void* p, size_t n) { bytes_.append(static_cast<const char*>(p), n); }
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(const std::string& b) : b_(b) {}
  std::uint64_t u64() {
    std::uint64_t v = 0;
    raw(&v, sizeof v);
    return v;
  }
  double f64() {
    double v = 0.0;
    raw(&v, sizeof v);
    return v;
  }
  std::string text() {
    const std::uint64_t n = u64();
    need(n);
    std::string s = b_.substr(at_, n);
    at_ += n;
    return s;
  }
  std::vector<double> column() {
    const std::uint64_t n = u64();
    if (n > (b_.size() - at_) / sizeof(double))
      throw std::runtime_error("a message column runs past its end");
    std::vector<double> c(n);
    if (n) raw(c.data(), n * sizeof(double));
    return c;
  }
  void end() const {
    if (at_ != b_.size()) throw std::runtime_error("a message has trailing bytes");
  }

 private:
  void need(size_t n) const {
    if (n > b_.size() - at_) throw std::runtime_error("a message ends early");
  }
  void raw(void* p, size_t n) {
    need(n);
    std::memcpy(p, b_.data() + at_, n);
    at_ += n;
  }
  const std::string& b_;
  size_t at_ = 0;
};

constexpr std::uint64_t kRequestMark = 0x57524351'00000001ull;  // "WRCQ", version 1
constexpr std::uint64_t kHistoryMark = 0x57524849'00000001ull;  // "WRHI", version 1

}  // namespace

RollHistory run_coupled(const CoupledSetup& setup, const CoupledRequest& r,
                        const std::atomic<bool>* stop) {
  const bool robust = r.condition >= 0;
  if (!setup.simulation) throw std::invalid_argument("run_coupled: no study");
  const bool periodic =
      setup.simulation->time_method == SimulationOptions::TimeMethod::harmonic_balance;
  if (!periodic && !setup.start) throw std::invalid_argument("run_coupled: no start checkpoint");
  if (robust && (!setup.conditions || r.condition >= static_cast<int>(setup.conditions->size()) ||
                 (!periodic && (!setup.condition_starts ||
                                setup.condition_starts->size() != setup.conditions->size()))))
    throw std::invalid_argument("run_coupled: no condition " + std::to_string(r.condition));
  const auto c = static_cast<size_t>(r.condition);
  SimulationOptions s =
      robust ? (*setup.conditions)[c].apply(*setup.simulation) : *setup.simulation;
  s.flaps.enabled = r.flaps;
  s.flaps.law = r.control.law;
  s.flaps.feedback = r.control.feedback;
  s.flaps.gains = r.control.gains;
  s.flaps.trigger_after = -1.0;
  if (periodic) {
    // The closed loop's limit cycle by harmonic balance, from the steady flow: the cycle
    // held from t = 0 through t_end.  A loop that leaves no cycle (the iteration's
    // amplitude falls to zero: the upright wing stable) is the wing at rest, flaps still.
    try {
      CoupledSimulation sim(s);
      if (sim.run(stop) == RunStatus::interrupted)
        throw Interrupted("evaluation " + r.id + " abandoned");
      return sim.history().repeated(s.time.t_end);
    } catch (const NoLimitCycle&) {
      RollHistory rest;
      if (s.flaps.enabled) rest.enable_flaps();
      rest.append({0.0});
      rest.append({s.time.t_end});
      return rest;
    }
  }
  CoupledSimulation sim(s, robust ? (*setup.condition_starts)[c] : *setup.start);
  if (sim.run(stop) == RunStatus::interrupted)
    throw Interrupted("evaluation " + r.id + " abandoned");
  return sim.history();
}

std::string encode(const CoupledRequest& r) {
  Writer w;
  w.u64(kRequestMark);
  w.text(r.id);
  w.u64(r.flaps ? 1 : 0);
  w.u64(static_cast<std::uint64_t>(static_cast<std::int64_t>(r.condition)));
  const FlapLaw& l = r.control.law;
  w.u64(static_cast<std::uint64_t>(l.decay));
  for (double v : {l.amplitude, l.frequency, l.t0, l.tau, l.rate}) w.f64(v);
  w.u64(r.control.feedback ? 1 : 0);
  const FeedbackGains& g = r.control.gains;
  for (double v : {g.kp, g.kd, g.ki, g.delay, g.lag, g.max_angle, g.max_rate, g.t0}) w.f64(v);
  return w.take();
}

CoupledRequest decode_request(const std::string& bytes) {
  Reader rd(bytes);
  if (rd.u64() != kRequestMark) throw std::runtime_error("not a coupled-evaluation request");
  CoupledRequest r;
  r.id = rd.text();
  r.flaps = rd.u64() != 0;
  r.condition = static_cast<int>(static_cast<std::int64_t>(rd.u64()));
  FlapLaw& l = r.control.law;
  const std::uint64_t decay = rd.u64();
  if (decay > static_cast<std::uint64_t>(FlapDecay::exponential))
    throw std::runtime_error("unknown flap decay");
  l.decay = static_cast<FlapDecay>(decay);
  for (double* v : {&l.amplitude, &l.frequency, &l.t0, &l.tau, &l.rate}) *v = rd.f64();
  r.control.feedback = rd.u64() != 0;
  FeedbackGains& g = r.control.gains;
  for (double* v : {&g.kp, &g.kd, &g.ki, &g.delay, &g.lag, &g.max_angle, &g.max_rate, &g.t0})
    *v = rd.f64();
  rd.end();
  return r;
}

std::string encode(const RollHistory& h) {
  Writer w;
  w.u64(kHistoryMark);
  w.u64(h.has_flaps() ? 1 : 0);
  for (const auto* c : {&h.t, &h.theta, &h.rate, &h.acceleration, &h.cr, &h.cn,
                        &h.subiteration_drop, &h.flap, &h.flap_rate, &h.flap_acc})
    w.column(*c);
  return w.take();
}

RollHistory decode_history(const std::string& bytes) {
  Reader rd(bytes);
  if (rd.u64() != kHistoryMark) throw std::runtime_error("not a roll history");
  RollHistory h;
  if (rd.u64() != 0) h.enable_flaps();
  for (auto* c : {&h.t, &h.theta, &h.rate, &h.acceleration, &h.cr, &h.cn, &h.subiteration_drop,
                  &h.flap, &h.flap_rate, &h.flap_acc})
    *c = rd.column();
  rd.end();
  const size_t n = h.t.size();
  for (const auto* c : {&h.theta, &h.rate, &h.acceleration, &h.cr, &h.cn, &h.subiteration_drop})
    if (c->size() != n) throw std::runtime_error("a roll history's columns differ in length");
  return h;
}

}  // namespace wr::optim
