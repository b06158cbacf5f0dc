#include "studies/sweep_verb.hpp"
#include "studies/provenance.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/io/output.hpp"
#include "optim/journal.hpp"
#include "optim/tuner.hpp"
#include "studies/interrupt.hpp"
#include "studies/plots.hpp"
#include "studies/progress.hpp"
#include "studies/ranks.hpp"
#include "studies/run.hpp"
#include "studies/study_files.hpp"
#include "studies/toml_reader.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace wr::study {

namespace {

// A varied key and its values.
struct Axis {
  std::string key;
  std::vector<double> values;
};

// One run of the sweep: its name, the values of the varied keys, its overrides.
struct Case {
  std::string id;
  std::string group;  // the named case of a case x key sweep (empty otherwise)
  std::vector<double> x;  // one value per axis (empty for named cases)
  std::vector<std::string> sets;
};

// Overrides for the runs at some values of a varied key ([[sweep.where]]).
struct Where {
  std::string key;
  std::vector<double> values;
  std::vector<std::string> sets;
};

struct SweepSettings {
  fs::path study;
  std::vector<Where> where;       // overrides at some values of a varied key
  std::vector<std::string> sets;  // applied to every run
  std::vector<Axis> axes;         // one or two
  std::vector<Case> cases;        // named cases instead of axes, or with one axis (each case over it)
  std::vector<std::string> groups;  // the named cases of a case x key sweep
  std::vector<std::string> columns = {"Cr_theta", "Cr_thetadot", "Cr_mean", "energy_per_cycle", "cycle_change"};
  int parallel = 0;               // runs at once (0: cores / threads_per_run)
  int threads_per_run = 1;
  std::string plot_y;             // the key of the family and the map (default: the first column)
};

std::string number_text(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// Whether v is one of `values` (to 1e-9 relative: a value written in the file again).
bool among(const std::vector<double>& values, double v) {
  return std::any_of(values.begin(), values.end(),
                     [&](double x) { return std::abs(x - v) <= 1e-9 * std::max(1.0, std::abs(x)); });
}

// The index of the varied key `key` (axes.size() if it does not vary).
size_t axis_of(const std::vector<Axis>& axes, const std::string& key) {
  return static_cast<size_t>(
      std::find_if(axes.begin(), axes.end(), [&](const Axis& a) { return a.key == key; }) - axes.begin());
}

// Each run at a value a [[sweep.where]] names takes its overrides (after the varied keys').
void apply_where(SweepSettings& s) {
  for (Case& c : s.cases)
    for (const Where& w : s.where) {
      const size_t a = axis_of(s.axes, w.key);
      if (a < c.x.size() && among(w.values, c.x[a])) c.sets.insert(c.sets.end(), w.sets.begin(), w.sets.end());
    }
}

SweepSettings read_sweep(TomlReader& r, const fs::path& file) {
  SweepSettings s;
  std::string study;
  if (!r.text("sweep.study", study)) throw InputError("sweep.study", "a sweep needs its base study file");
  s.study = fs::path(study).is_absolute() ? fs::path(study) : file.parent_path() / study;
  r.texts("sweep.set", s.sets);
  r.texts("sweep.columns", s.columns);
  if (s.columns.empty()) throw InputError("sweep.columns", "needs at least one summary key");
  r.integer("sweep.parallel", s.parallel, 0, 1024);
  r.integer("sweep.threads_per_run", s.threads_per_run, 1, 1024);
  s.plot_y = s.columns.front();
  r.text("sweep.plot_y", s.plot_y);
  // Varied keys: sweep.vary = [{key = "...", values = [...]} or {key, range = [a, b, n], log}]
  for (int k = 0; k < 3; ++k) {
    const std::string at = "sweep.vary[" + std::to_string(k) + "]";
    if (!r.has(at)) break;
    if (k == 2) throw InputError("sweep.vary", "one or two keys can vary (use [[sweep.case]] for other designs)");
    Axis a;
    if (!r.text(at + ".key", a.key)) throw InputError(at + ".key", "each varied key needs key = \"section.key\"");
    if (a.key.find('.') == std::string::npos) throw InputError(at + ".key", "expected section.key, got \"" + a.key + "\"");
    const bool has_values = r.numbers(at + ".values", a.values, 0, "[2.0, 4.0, 6.0]");
    std::vector<double> range;
    const bool has_range = r.numbers(at + ".range", range, 3, "[first, last, points]");
    bool log = false;
    r.boolean(at + ".log", log);
    if (has_values == has_range)
      throw InputError(at, "give either values = [...] or range = [first, last, points] for " + a.key);
    if (has_range) {
      const double n = range[2];
      if (!(n >= 1.0 && n <= 10000.0 && n == std::floor(n)))
        throw InputError(at + ".range", "the number of points must be a whole number in [1, 10000], got " + number_text(n));
      if (log && !(range[0] > 0.0 && range[1] > 0.0))
        throw InputError(at + ".range", "a log range needs positive ends");
      const int m = static_cast<int>(n);
      for (int i = 0; i < m; ++i) {
        const double f = m == 1 ? 0.0 : static_cast<double>(i) / (m - 1);
        a.values.push_back(log ? range[0] * std::pow(range[1] / range[0], f) : range[0] + f * (range[1] - range[0]));
      }
    }
    if (a.values.empty()) throw InputError(at + ".values", "the list of values is empty");
    for (const Axis& b : s.axes)
      if (b.key == a.key) throw InputError(at + ".key", a.key + " varies twice");
    s.axes.push_back(a);
  }
  for (int k = 0;; ++k) {
    const std::string at = "sweep.case[" + std::to_string(k) + "]";
    if (!r.has(at)) break;
    Case c;
    if (!r.text(at + ".name", c.id)) throw InputError(at + ".name", "each case needs a name");
    r.texts(at + ".set", c.sets);
    for (char ch : c.id)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.'))
        throw InputError(at + ".name", "\"" + c.id + "\" is not a folder name (letters, digits, - _ .)");
    for (const Case& d : s.cases)
      if (d.id == c.id) throw InputError(at + ".name", "two cases are named \"" + c.id + "\"");
    s.cases.push_back(c);
  }
  for (int k = 0;; ++k) {
    const std::string at = "sweep.where[" + std::to_string(k) + "]";
    if (!r.has(at)) break;
    Where w;
    if (!r.text(at + ".key", w.key)) throw InputError(at + ".key", "each [[sweep.where]] needs key = \"section.key\" (a varied key)");
    if (!r.numbers(at + ".values", w.values, 0, "[40.0]") || w.values.empty())
      throw InputError(at + ".values", "each [[sweep.where]] needs the values of " + w.key + " it applies at");
    if (!r.texts(at + ".set", w.sets) || w.sets.empty())
      throw InputError(at + ".set", "each [[sweep.where]] needs its overrides, set = [\"section.key=value\"]");
    const size_t axis = axis_of(s.axes, w.key);
    if (axis == s.axes.size()) throw InputError(at + ".key", w.key + " is not a varied key of this sweep");
    for (double v : w.values)
      if (!among(s.axes[axis].values, v))
        throw InputError(at + ".values", number_text(v) + " is not one of the values of " + w.key);
    s.where.push_back(w);
  }
  if (s.axes.empty() && s.cases.empty())
    throw InputError("sweep", "nothing varies: give [[sweep.vary]] (one or two keys) or [[sweep.case]]");
  if (s.axes.size() > 1 && !s.cases.empty())
    throw InputError("sweep", "[[sweep.case]] combines with one [[sweep.vary]] key only (each case over its values)");
  r.reject_unknown();
  if (!s.cases.empty() && s.axes.size() == 1) {
    // Each named case over the varied key's values: one curve per case.
    std::vector<Case> named;
    named.swap(s.cases);
    const Axis& a = s.axes[0];
    for (const Case& c : named) {
      s.groups.push_back(c.id);
      for (size_t i = 0; i < a.values.size(); ++i) {
        Case k;
        std::ostringstream id;
        id << c.id << '-' << std::setfill('0') << std::setw(2) << i;
        k.id = id.str();
        k.group = c.id;
        k.x.push_back(a.values[i]);
        k.sets = c.sets;
        k.sets.push_back(a.key + "=" + number_text(a.values[i]));
        s.cases.push_back(k);
      }
    }
    apply_where(s);
    return s;
  }
  // The grid of the varied keys' values, the first key varying fastest.
  if (!s.axes.empty()) {
    const size_t n0 = s.axes[0].values.size(), n1 = s.axes.size() > 1 ? s.axes[1].values.size() : 1;
    for (size_t j = 0; j < n1; ++j)
      for (size_t i = 0; i < n0; ++i) {
        Case c;
        std::ostringstream id;
        id << "run-" << std::setfill('0') << std::setw(4) << (i + n0 * j);
        c.id = id.str();
        c.x.push_back(s.axes[0].values[i]);
        c.sets.push_back(s.axes[0].key + "=" + number_text(s.axes[0].values[i]));
        if (s.axes.size() > 1) {
          c.x.push_back(s.axes[1].values[j]);
          c.sets.push_back(s.axes[1].key + "=" + number_text(s.axes[1].values[j]));
        }
        s.cases.push_back(c);
      }
  }
  apply_where(s);
  return s;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// A summary value by key; "a.b" reaches into the object a (vortex_left.y).
const json* value_at(const json& sum, const std::string& key) {
  if (sum.contains(key)) return &sum.at(key);
  const size_t dot = key.find('.');
  if (dot == std::string::npos) return nullptr;
  const std::string head = key.substr(0, dot);
  if (!sum.contains(head) || !sum.at(head).is_object()) return nullptr;
  return value_at(sum.at(head), key.substr(dot + 1));
}

std::string cell_of(const json& sum, const std::string& key) {
  const json* p = value_at(sum, key);
  if (!p) return "";
  const json& v = *p;
  if (v.is_number()) return number_text(v.get<double>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_null()) return "";
  return v.dump();
}

}  // namespace

namespace {

// A sweep read and checked: its settings, every run's study, its folder.
struct Prepared {
  std::string name;
  SweepSettings s;
  std::vector<Study> studies;
  fs::path out;
};

Prepared prepare(const SweepCommand& c) {
  Prepared p;
  p.name = c.sweep.stem().string();
  TomlReader reader(read_text(c.sweep, "sweep file"), c.sweep.string());
  std::vector<std::string> run_sets;
  for (const auto& ov : c.overrides) {
    if (ov.rfind("sweep.", 0) == 0) reader.set(ov);
    else run_sets.push_back(ov);
  }
  p.s = read_sweep(reader, c.sweep);
  const std::string base_text = read_study(p.s.study);
  const std::string base_name = p.s.study.stem().string();
  // Every run's study is parsed and validated before any run.
  for (const Case& k : p.s.cases) {
    std::vector<std::string> sets = p.s.sets;
    sets.insert(sets.end(), run_sets.begin(), run_sets.end());
    sets.insert(sets.end(), k.sets.begin(), k.sets.end());
    try {
      Study st = parse(base_text, base_name + " " + k.id, sets);
      st.output.snapshots.clear();
      p.studies.push_back(st);
    } catch (const InputError& e) {
      throw InputError(e.key(), std::string("in sweep run ") + k.id + ": " + e.what());
    }
  }
  p.out = c.out.empty() ? fs::path("runs") / p.name : c.out;
  return p;
}

// A run's journal entry before its result: its id, varied keys and folder.
optim::Evaluation entry_of(const Case& k, const std::vector<std::string>& names) {
  optim::Evaluation e;
  e.tag = k.id;
  e.law = "sweep";
  e.names = names;
  e.x = k.x;
  e.history = (fs::path("runs") / k.id).string();
  return e;
}

// One run of the sweep, in its folder OUT/runs/<id>, on threads_per_run threads: its
// journal entry (failed, with the message, when the run failed).  Throws
// Interrupted when SIGINT or SIGTERM stopped it (not a result).
optim::Evaluation run_case(const Prepared& p, size_t i, const std::vector<std::string>& names) {
  omp_set_num_threads(p.s.threads_per_run);
  optim::Evaluation e = entry_of(p.s.cases[i], names);
  const auto t1 = std::chrono::steady_clock::now();
  try {
    RunOptions ro;
    ro.out_dir = p.out / e.history;
    ro.quiet = true;
    ro.replace_partial = true;  // a run cut short earlier is run again whole (the journal says which)
    run(p.studies[i], ro);
  } catch (const Interrupted&) {
    throw;
  } catch (const std::exception& ex) {
    e.status = optim::Status::failed;
    e.message = ex.what();
  }
  e.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  return e;
}

size_t case_index(const std::string& task, const Prepared& p) {
  const size_t i = std::stoul(task);
  if (i >= p.s.cases.size()) throw std::runtime_error("no sweep run " + task);
  return i;
}

std::vector<std::string> axis_names(const SweepSettings& s) {
  std::vector<std::string> names;
  for (const Axis& a : s.axes) names.push_back(a.key);
  return names;
}

// A rank above 0: the same sweep read, its runs done as rank 0 hands them out.
void serve_sweep(const SweepCommand& c) {
  ranks::serve_study<Prepared>([&] { return prepare(c); }, [](Prepared& p, const std::string& task) {
    return optim::to_json_line(run_case(p, case_index(task, p), axis_names(p.s)));
  });
}

}  // namespace

std::string run_sweep(const SweepCommand& c) {
  if (ranks::Session::rank() > 0) {
    serve_sweep(c);
    return "";
  }
  const auto wall0 = std::chrono::steady_clock::now();
  const Prepared prepared = prepare(c);
  const SweepSettings& s = prepared.s;
  const std::string& name = prepared.name;
  const fs::path& out = prepared.out;
  fs::create_directories(out);
  optim::Journal journal(out / "journal.jsonl", c.resume);  // never overwritten without --resume
  InterruptGuard guard;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // Under MPI every rank runs one run at a time; else runs share the cores' threads.
  std::optional<ranks::Pool> pool;
  if (ranks::Session::active())
    pool.emplace([&](const std::string& task) {
      return optim::to_json_line(run_case(prepared, case_index(task, prepared), axis_names(s)));
    });
  const int parallel = pool ? pool->slots() : s.parallel > 0 ? s.parallel : std::max(1, cores / s.threads_per_run);
  const std::vector<std::string> names = axis_names(s);

  const int total = static_cast<int>(s.cases.size());
  std::mutex m;
  int done = 0, reused = 0, failed = 0;
  double runs_wall = 0.0;
  Progress bar(name + " sweep", total);
  std::vector<std::function<void()>> jobs;
  for (size_t i = 0; i < s.cases.size(); ++i)
    jobs.emplace_back([&, i] {
      const Case& k = s.cases[i];
      if (InterruptGuard::raised()) return;
      if (journal.find(k.id, k.x)) {
        std::lock_guard<std::mutex> lock(m);
        ++done;
        ++reused;
        bar.update(done, k.id + " (from the journal)");
        return;
      }
      optim::Evaluation e;
      try {
        e = pool ? optim::from_json_line(pool->run(std::to_string(i))) : run_case(prepared, i, names);
      } catch (const Interrupted&) {
        return;  // not a result: the sweep stops
      } catch (const std::exception& ex) {  // a rank that could not run it
        e = entry_of(k, names);
        e.status = optim::Status::failed;
        e.message = ex.what();
      }
      journal.append(e);
      std::lock_guard<std::mutex> lock(m);
      ++done;
      runs_wall += e.wall_s;
      if (e.status != optim::Status::ok) ++failed;
      bar.update(done, k.id);
    });
  optim::run_parallel(jobs, parallel);
  pool.reset();  // the other ranks are released
  if (InterruptGuard::raised())
    throw Interrupted("sweep interrupted after " + std::to_string(done) + " of " + std::to_string(total) +
                      " runs; the journal keeps every finished run: continue with --resume");

  // The table, from each run's summary.json.
  std::ostringstream csv;
  const bool grouped = !s.groups.empty();
  csv << "run";
  if (grouped) csv << ",case";
  for (const Axis& a : s.axes) csv << ',' << a.key;
  for (const auto& col : s.columns) csv << ',' << col;
  csv << ",status\n";
  std::map<std::string, optim::Evaluation> by_id;
  for (const auto& e : journal.entries()) by_id[e.tag] = e;
  json table = json::array();
  for (const Case& k : s.cases) {
    const optim::Evaluation& e = by_id[k.id];
    json sum;
    const fs::path sp = out / "runs" / k.id / "summary.json";
    if (e.status == optim::Status::ok && fs::exists(sp)) sum = json::parse(read_text(sp, "run summary"));
    csv << k.id;
    if (grouped) csv << ',' << k.group;
    for (double v : k.x) csv << ',' << number_text(v);
    json row = {{"run", k.id}, {"status", optim::status_name(e.status)}};
    if (grouped) row["case"] = k.group;
    for (size_t a = 0; a < s.axes.size(); ++a) row[s.axes[a].key] = k.x[a];
    for (const auto& col : s.columns) {
      csv << ',' << cell_of(sum, col);
      const json* v = value_at(sum, col);
      row[col] = v ? *v : json(nullptr);
    }
    csv << ',' << optim::status_name(e.status) << '\n';
    if (!e.message.empty()) row["message"] = e.message;
    table.push_back(row);
  }
  io::write_atomic(out / "sweep.csv", csv.str());
  json summary;
  summary["sweep"] = name;
  summary["study"] = s.study.string();
  summary["runs"] = total;
  summary["runs_reused_from_journal"] = reused;
  summary["runs_failed"] = failed;
  summary["parallel"] = parallel;
  summary["ranks"] = ranks::Session::size();
  summary["threads_per_run"] = s.threads_per_run;
  summary["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  summary["runs_wall_s_sum"] = runs_wall;  // of the runs done now (the parallel efficiency)
  summary["table"] = table;
  stamp(summary, {c.sweep, s.study});
  io::write_atomic(out / "summary.json", summary.dump(2) + "\n");

  // Plots: the family of curves, and the map with its zero contour for two keys.
  if (!s.axes.empty()) {
    int ycol = 0;
    for (size_t k = 0; k < s.columns.size(); ++k)
      if (s.columns[k] == s.plot_y) ycol = static_cast<int>(2 + (grouped ? 1 : 0) + s.axes.size() + k);
    if (ycol == 0) throw InputError("sweep.plot_y", "\"" + s.plot_y + "\" is not one of sweep.columns");
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,650 font 'Sans,11'\nset grid\nset termoption noenhanced\n"
       << "set datafile separator ','\nset output 'sweep.png'\nset title '" << name << ": " << s.plot_y << "'\n"
       << "set xlabel '" << s.axes[0].key << "'\nset ylabel '" << s.plot_y << "'\nset key outside right\n"
       << "set xzeroaxis lw 2\nplot ";
    if (grouped) {
      // One curve per named case, from blocks of the table.
      std::ostringstream fam;
      fam.precision(10);
      for (const std::string& grp : s.groups) {
        fam << "# " << grp << '\n';
        for (const json& row : table)
          if (row["case"] == grp && row[s.plot_y].is_number())
            fam << row[s.axes[0].key].get<double>() << ',' << number_text(row[s.plot_y].get<double>()) << '\n';
        fam << "\n\n";
      }
      io::write_atomic(out / "sweep_family.dat", fam.str());
      for (size_t b = 0; b < s.groups.size(); ++b)
        gp << (b ? ", " : "") << "'sweep_family.dat' index " << b << " using 1:2 with linespoints pt " << 5 + 2 * (b / 8)
           << " lw 2 dt " << 1 + b / 8 << " title '" << s.groups[b] << "'";  // 8 colours, then dashes
      gp << "\n";
    } else if (s.axes.size() == 1) {
      gp << "'sweep.csv' skip 1 using 2:" << ycol << " with linespoints pt 7 lw 2 notitle\n";
    } else {
      bool first = true;
      for (double v : s.axes[1].values) {
        gp << (first ? "" : ", ") << "'sweep.csv' skip 1 using 2:(abs($3 - (" << number_text(v) << ")) < 1e-9 ? $"
           << ycol << " : 1/0) with linespoints pt 7 lw 2 title '" << s.axes[1].key << " " << number_text(v) << "'";
        first = false;
      }
      gp << "\n";
      // The map: blocks of the second key's rows for splot.
      std::ostringstream grid;
      grid.precision(10);
      const size_t n0 = s.axes[0].values.size();
      for (size_t j = 0; j < s.axes[1].values.size(); ++j) {
        for (size_t i = 0; i < n0; ++i) {
          const json& row = table[i + n0 * j];
          const json& y = row[s.plot_y];
          grid << s.axes[0].values[i] << ' ' << s.axes[1].values[j] << ' '
               << (y.is_number() ? number_text(y.get<double>()) : std::string("NaN")) << '\n';
        }
        grid << '\n';
      }
      io::write_atomic(out / "sweep_map.dat", grid.str());
      double span = 0.0;
      for (const json& row : table)
        if (row[s.plot_y].is_number()) span = std::max(span, std::abs(row[s.plot_y].get<double>()));
      if (span == 0.0) span = 1.0;
      // The zero contour as a table first (there may be none), then the map.
      std::ostringstream ct;
      ct << "set view map\nset contour base\nset cntrparam levels discrete 0\nunset surface\n"
         << "set table 'sweep_zero.dat'\nsplot 'sweep_map.dat' using 1:2:3 with lines\nunset table\n";
      std::error_code ec;
      fs::remove(out / "sweep_zero.dat", ec);
      gnuplot(out, ct.str());
      bool zero = false;
      if (fs::exists(out / "sweep_zero.dat"))
        for (const auto& line : lines_of(read_text(out / "sweep_zero.dat", "contour table")))
          if (!line.empty() && line[0] != '#') zero = true;
      // Runs that failed (a diverged flow): marked, not coloured.
      std::ostringstream bad;
      bad.precision(10);
      for (size_t j = 0; j < s.axes[1].values.size(); ++j)
        for (size_t i = 0; i < n0; ++i)
          if (!table[i + n0 * j][s.plot_y].is_number())
            bad << s.axes[0].values[i] << ' ' << s.axes[1].values[j] << " 0\n";
      const bool any_bad = !bad.str().empty();
      if (any_bad) io::write_atomic(out / "sweep_failed.dat", bad.str());
      else fs::remove(out / "sweep_failed.dat", ec);
      std::ostringstream mp;
      mp << "set terminal pngcairo size 900,700 font 'Sans,11'\nset termoption noenhanced\nset output 'sweep_map.png'\n"
         << "set title '" << name << ": " << s.plot_y << (zero ? " (black: the zero contour)" : " (no zero crossing)")
         << "'\nset xlabel '" << s.axes[0].key << "'\nset ylabel '" << s.axes[1].key << "'\n"
         << "set view map\nset pm3d map interpolate 4,4\nset palette defined (-1 'blue', 0 'white', 1 'red')\n"
         << "set cbrange [" << -span << ":" << span << "]\nset key at screen 0.5,0.03 center horizontal\n"
         << "splot 'sweep_map.dat' using 1:2:3 with pm3d notitle"
         << (zero ? ", 'sweep_zero.dat' using 1:2:(0) with lines lw 3 lc rgb 'black' title 'zero'" : "")
         << ", 'sweep_map.dat' using 1:2:(0) with points pt 7 ps 0.6 lc rgb 'gray30' title 'runs'"
         << (any_bad ? ", 'sweep_failed.dat' using 1:2:3 with points pt 2 ps 2 lw 2 lc rgb 'red' title 'failed'" : "")
         << "\n";
      gnuplot(out, mp.str());
    }
    gnuplot(out, gp.str());
  }
  if (failed > 0) std::fprintf(stderr, "wingrock: warning: %d of %d runs failed (see sweep.csv)\n", failed, total);
  return csv.str();
}

}  // namespace wr::study
