#include "core/coupling/checkpoint.hpp"

#include <cstring>
#include <fstream>
#include <sstream>

#include "core/io/output.hpp"

namespace wr {

namespace {

constexpr char kMagic[8] = {'W', 'R', 'C', 'K', 'P', 'T', '\0', '\1'};

std::uint64_t fnv1a(const char* data, size_t n, std::uint64_t h = 1469598103934665603ull) {
  for (size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    buf_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void put_array(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    if (!v.empty()) buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_string(const std::string& v) {
    put<std::uint64_t>(v.size());
    buf_.append(v);
  }
  std::string& buffer() { return buf_; }

 private:
  std::string buf_;
};

class Reader {
 public:
  Reader(const std::string& data, const std::string& file) : d_(data), file_(file) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, d_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  // A length-prefixed array of trivially copyable values.
  template <class T>
  std::vector<T> get_array(size_t limit) {
    const auto n = get<std::uint64_t>();
    if (n > limit) fail("corrupted (array size " + std::to_string(n) + ")");
    need(n * sizeof(T));
    std::vector<T> v(n);
    if (n > 0) std::memcpy(static_cast<void*>(v.data()), d_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  std::string get_string(size_t limit) {
    const auto n = get<std::uint64_t>();
    if (n > limit) fail("corrupted (string size " + std::to_string(n) + ")");
    need(n);
    std::string v(d_.data() + pos_, n);
    pos_ += n;
    return v;
  }
  size_t pos() const { return pos_; }
  [[noreturn]] void fail(const std::string& why) const { throw CheckpointError(file_ + ": " + why); }

 private:
  void need(size_t n) const {
    if (pos_ + n > d_.size()) fail("truncated checkpoint");
  }
  const std::string& d_;
  std::string file_;
  size_t pos_ = 0;
};

}  // namespace

std::uint64_t grid_signature(const Grid& g) {
  std::uint64_t h = 1469598103934665603ull;
  for (int k = 0; k <= g.nk(); ++k)
    for (int j = 0; j <= g.nj(); ++j)
      for (int i = 0; i < g.ni(); ++i) h = fnv1a(reinterpret_cast<const char*>(g.point(i, j, k).data()), 24, h);
  return h;
}

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& c) {
  Writer w;
  w.buffer().append(kMagic, 8);
  w.put<std::uint32_t>(kCheckpointVersion);
  const CheckpointProvenance& pv = c.provenance;
  w.put_string(pv.study_name);
  w.put_string(pv.study);
  w.put_string(pv.run_folder);
  w.put<std::uint64_t>(pv.pieces.size());
  for (const RunPiece& p : pv.pieces) {
    w.put(p.t_start);
    w.put(p.t_end);
    w.put<std::int64_t>(p.steps);
    w.put(p.wall_s);
  }
  w.put<std::int32_t>(c.ni);
  w.put<std::int32_t>(c.nj);
  w.put<std::int32_t>(c.nk);
  w.put<std::uint64_t>(c.grid_signature);
  const MarchState& m = c.march;
  w.put(m.t);
  w.put<std::int64_t>(m.step);
  w.put(m.body.theta);
  w.put(m.body.rate);
  w.put(m.body.acceleration);
  w.put(m.cr);
  w.put(m.cn);
  w.put(m.cr_prev);
  w.put<std::uint8_t>(m.have_prev ? 1 : 0);
  w.put(m.last_drop);
  w.put(m.flap.angle);
  w.put(m.flap.rate);
  w.put(m.flap.acceleration);
  w.put<std::uint8_t>(c.flow.have_history ? 1 : 0);
  w.put<std::int64_t>(c.flow.steps);
  w.put_array(c.flow.q);
  w.put_array(c.flow.qn);
  w.put_array(c.flow.qnm1);
  // The history rows, column by column (core/io/history.hpp).
  const RollHistory& h = c.history;
  w.put<std::uint8_t>(h.has_flaps() ? 1 : 0);
  for (const auto* v : {&h.t, &h.theta, &h.rate, &h.acceleration, &h.cr, &h.cn, &h.subiteration_drop})
    w.put_array(*v);
  if (h.has_flaps())
    for (const auto* v : {&h.flap, &h.flap_rate, &h.flap_acc}) w.put_array(*v);
  w.put(m.flap_law_t0);
  w.put<std::uint8_t>(m.flap_trigger_armed ? 1 : 0);
  w.put<std::uint8_t>(c.flow.moving ? 1 : 0);
  for (const auto* v : {&c.flow.vol_pending, &c.flow.vol_n, &c.flow.vol_nm1, &c.flow.sweep_i, &c.flow.sweep_j,
                        &c.flow.sweep_k})
    w.put_array(*v);
  w.put<std::uint8_t>(c.flaps ? 1 : 0);
  if (c.flaps) {
    std::vector<double> pts;
    for (const Vec3& p : c.points) pts.insert(pts.end(), {p.x(), p.y(), p.z()});
    w.put_array(pts);
    const auto& d = c.deformation;
    w.put(d.theta21);
    for (const auto* v : {&d.uy, &d.uz, &d.uy_prev, &d.uz_prev}) w.put_array(*v);
    w.put<std::uint8_t>(d.have_prev ? 1 : 0);
  }
  // The feedback law's state (empty without it).
  const FeedbackState& fb = m.feedback;
  w.put(fb.t);
  w.put(fb.integral);
  w.put(fb.flap.angle);
  w.put(fb.flap.rate);
  w.put(fb.flap.acceleration);
  std::vector<double> samples;
  for (const FeedbackSample& s : fb.samples) samples.insert(samples.end(), {s.t, s.theta, s.rate});
  w.put_array(samples);
  const std::uint64_t sum = fnv1a(w.buffer().data(), w.buffer().size());
  w.put(sum);
  std::filesystem::create_directories(path.parent_path().empty() ? "." : path.parent_path());
  io::write_atomic(path, w.buffer());
}

namespace {

std::string load_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path.string() + ": cannot open the checkpoint");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The magic, version and checksum; then the provenance (version 6 on).
std::uint32_t read_header(const std::string& data, Reader& r, CheckpointProvenance& pv) {
  if (data.size() < 8 || std::memcmp(data.data(), kMagic, 8) != 0) r.fail("not a wingrock checkpoint");
  (void)r.get<std::uint64_t>();  // magic
  const auto version = r.get<std::uint32_t>();
  if (version != kCheckpointVersion && version != 5)
    r.fail("checkpoint format version " + std::to_string(version) + ", this build reads 5 and " +
           std::to_string(kCheckpointVersion));
  if (data.size() < 16) r.fail("truncated checkpoint");
  std::uint64_t stored;
  std::memcpy(&stored, data.data() + data.size() - 8, 8);
  if (fnv1a(data.data(), data.size() - 8) != stored) r.fail("truncated or corrupted checkpoint (checksum)");
  if (version >= 6) {
    const size_t limit = 1u << 26;
    pv.study_name = r.get_string(limit);
    pv.study = r.get_string(limit);
    pv.run_folder = r.get_string(limit);
    const auto n = r.get<std::uint64_t>();
    if (n > 100000) r.fail("corrupted (pieces)");
    for (std::uint64_t k = 0; k < n; ++k) {
      RunPiece p;
      p.t_start = r.get<double>();
      p.t_end = r.get<double>();
      p.steps = static_cast<long>(r.get<std::int64_t>());
      p.wall_s = r.get<double>();
      pv.pieces.push_back(p);
    }
  }
  return version;
}

}  // namespace

CheckpointInfo read_checkpoint_info(const std::filesystem::path& path) {
  const std::string data = load_file(path);
  Reader r(data, path.string());
  CheckpointInfo info;
  info.version = read_header(data, r, info.provenance);
  for (int d = 0; d < 3; ++d) (void)r.get<std::int32_t>();
  (void)r.get<std::uint64_t>();
  info.t = r.get<double>();
  info.step = static_cast<long>(r.get<std::int64_t>());
  return info;
}

Checkpoint read_checkpoint(const std::filesystem::path& path, const Grid& grid) {
  const std::string data = load_file(path);
  Reader r(data, path.string());
  Checkpoint c;
  read_header(data, r, c.provenance);
  c.ni = r.get<std::int32_t>();
  c.nj = r.get<std::int32_t>();
  c.nk = r.get<std::int32_t>();
  c.grid_signature = r.get<std::uint64_t>();
  if (c.ni != grid.ni() || c.nj != grid.nj() || c.nk != grid.nk())
    r.fail("checkpoint grid is " + std::to_string(c.ni) + " x " + std::to_string(c.nj) + " x " +
           std::to_string(c.nk) + " cells, the study's is " + std::to_string(grid.ni()) + " x " +
           std::to_string(grid.nj()) + " x " + std::to_string(grid.nk()));
  if (c.grid_signature != grid_signature(grid)) r.fail("checkpoint was written on a different grid (geometry or spacing)");
  MarchState& m = c.march;
  m.t = r.get<double>();
  m.step = r.get<std::int64_t>();
  m.body.theta = r.get<double>();
  m.body.rate = r.get<double>();
  m.body.acceleration = r.get<double>();
  m.cr = r.get<double>();
  m.cn = r.get<double>();
  m.cr_prev = r.get<double>();
  m.have_prev = r.get<std::uint8_t>() != 0;
  m.last_drop = r.get<double>();
  m.flap.angle = r.get<double>();
  m.flap.rate = r.get<double>();
  m.flap.acceleration = r.get<double>();
  c.flow.have_history = r.get<std::uint8_t>() != 0;
  c.flow.steps = r.get<std::int64_t>();
  const size_t limit = 64ull * static_cast<size_t>(grid.cells()) + 1000000;
  c.flow.q = r.get_array<State>(limit);
  c.flow.qn = r.get_array<State>(limit);
  c.flow.qnm1 = r.get_array<State>(limit);
  {
    RollHistory& h = c.history;
    const bool flaps = r.get<std::uint8_t>() != 0;
    const size_t rows = 100000000;
    for (auto* v : {&h.t, &h.theta, &h.rate, &h.acceleration, &h.cr, &h.cn, &h.subiteration_drop})
      *v = r.get_array<double>(rows);
    if (flaps) {
      for (auto* v : {&h.flap, &h.flap_rate, &h.flap_acc}) *v = r.get_array<double>(rows);
      h.enable_flaps();
    }
    for (const auto* v : {&h.theta, &h.rate, &h.acceleration, &h.cr, &h.cn, &h.subiteration_drop})
      if (v->size() != h.t.size()) r.fail("corrupted (history columns of unequal length)");
    if (flaps && (h.flap.size() != h.t.size() || h.flap_rate.size() != h.t.size() || h.flap_acc.size() != h.t.size()))
      r.fail("corrupted (flap columns of unequal length)");
  }
  m.flap_law_t0 = r.get<double>();
  m.flap_trigger_armed = r.get<std::uint8_t>() != 0;
  c.flow.moving = r.get<std::uint8_t>() != 0;
  for (auto* v : {&c.flow.vol_pending, &c.flow.vol_n, &c.flow.vol_nm1, &c.flow.sweep_i, &c.flow.sweep_j,
                  &c.flow.sweep_k})
    *v = r.get_array<double>(limit);
  c.flaps = r.get<std::uint8_t>() != 0;
  if (c.flaps) {
    const std::vector<double> pts = r.get_array<double>(limit);
    if (pts.size() != 3 * grid.points().size()) r.fail("corrupted (deformed grid size)");
    for (size_t p = 0; p < pts.size(); p += 3) c.points.emplace_back(pts[p], pts[p + 1], pts[p + 2]);
    auto& d = c.deformation;
    d.theta21 = r.get<double>();
    for (auto* v : {&d.uy, &d.uz, &d.uy_prev, &d.uz_prev}) *v = r.get_array<double>(limit);
    d.have_prev = r.get<std::uint8_t>() != 0;
  }
  FeedbackState& fb = m.feedback;
  fb.t = r.get<double>();
  fb.integral = r.get<double>();
  fb.flap.angle = r.get<double>();
  fb.flap.rate = r.get<double>();
  fb.flap.acceleration = r.get<double>();
  const std::vector<double> samples = r.get_array<double>(limit);
  if (samples.size() % 3 != 0) r.fail("corrupted (feedback samples)");
  for (size_t i = 0; i < samples.size(); i += 3) fb.samples.push_back({samples[i], samples[i + 1], samples[i + 2]});
  if (r.pos() + 8 != data.size()) r.fail("corrupted checkpoint (trailing bytes)");
  return c;
}

}  // namespace wr
