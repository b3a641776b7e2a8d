#include "ensemble.hpp"

#include "dry_run.hpp"
#include "run.hpp"

#include "scour/io/snapshot.hpp"

#include <fcntl.h>
#include <omp.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace scour::app {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_ensemble_stop = 0;
extern "C" void on_ensemble_signal(int) { g_ensemble_stop = 1; }

// What became of a member (members.csv "state").
enum class State { Pending, Running, Completed, Unstable, Failed, Interrupted };
const char* state_name(State s) {
  switch (s) {
    case State::Pending: return "pending";
    case State::Running: return "running";
    case State::Completed: return "completed";
    case State::Unstable: return "unstable";
    case State::Failed: return "failed";
    case State::Interrupted: return "interrupted";
  }
  return "?";
}
State state_from(const std::string& s) {
  for (State t : {State::Pending, State::Running, State::Completed, State::Unstable, State::Failed, State::Interrupted})
    if (s == state_name(t)) return t;
  throw scene::CaseError("members.csv: unknown member state '" + s + "'");
}
bool finished(State s) { return s == State::Completed || s == State::Unstable || s == State::Failed; }

struct Member {
  int seed = 0;
  std::string name;  // 001, 002, ...
  State state = State::Pending;
  int exit_code = -1;
  double wall_seconds = 0;
  std::string message;
  pid_t pid = -1;
};

// The ensemble's own settings (DIR/ensemble.cfg: "key = value" lines).
struct Settings {
  int members = 0;
  double jitter = 0;
  double time_end = 0;
};

void write_settings(const fs::path& dir, const Settings& s) {
  std::ostringstream o;
  o.precision(17);
  o << "# scour ensemble: the members run case.toml with case.seed = 1..members and particles.jitter\n"
    << "members = " << s.members << "\njitter = " << s.jitter << "\ntime_end = " << s.time_end << "\n";
  io::write_text_atomic(dir / "ensemble.cfg", o.str());
}

Settings read_settings(const fs::path& dir) {
  std::ifstream in(dir / "ensemble.cfg");
  if (!in) throw scene::CaseError("--resume " + dir.string() + ": no ensemble.cfg there (not an ensemble directory)");
  Settings s;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    std::string key = line.substr(0, eq);
    key.erase(key.find_last_not_of(' ') + 1);
    const double v = std::strtod(line.c_str() + eq + 1, nullptr);
    if (key == "members") s.members = static_cast<int>(v);
    if (key == "jitter") s.jitter = v;
    if (key == "time_end") s.time_end = v;
  }
  if (s.members < 2) throw scene::CaseError((dir / "ensemble.cfg").string() + ": members must be >= 2");
  return s;
}

std::string member_name(int k) {
  char b[16];
  std::snprintf(b, sizeof b, "%03d", k);
  return b;
}

// members.csv: one row per member; the message is the last line of the member's log.
void write_members(const fs::path& dir, const std::vector<Member>& m) {
  std::ostringstream o;
  o << "member,seed,state,exit_code,wall_seconds,message\n";
  for (const auto& x : m) {
    std::string msg = x.message;
    std::replace(msg.begin(), msg.end(), ',', ';');
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    o << x.name << "," << x.seed << "," << state_name(x.state) << "," << x.exit_code << "," << x.wall_seconds << ","
      << msg << "\n";
  }
  io::write_text_atomic(dir / "members.csv", o.str());
}

std::vector<Member> read_members(const fs::path& dir, int n) {
  std::vector<Member> m(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    m[static_cast<std::size_t>(k)].seed = k + 1;
    m[static_cast<std::size_t>(k)].name = member_name(k + 1);
  }
  std::ifstream in(dir / "members.csv");
  if (!in) return m;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string f[6];
    for (auto& x : f) std::getline(s, x, ',');
    const int seed = std::atoi(f[1].c_str());
    if (seed < 1 || seed > n) continue;
    Member& x = m[static_cast<std::size_t>(seed - 1)];
    x.state = state_from(f[2]);
    if (x.state == State::Running) x.state = State::Interrupted;  // the ensemble died while it ran
    x.exit_code = std::atoi(f[3].c_str());
    x.wall_seconds = std::strtod(f[4].c_str(), nullptr);
    x.message = f[5];
  }
  return m;
}

std::string last_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

// A number of our own summary.json ("key": value); 0 when it is not there.
double summary_number(const fs::path& file, const std::string& key) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  const std::string text = s.str(), tag = "\"" + key + "\":";
  const auto at = text.find(tag);
  return at == std::string::npos ? 0.0 : std::strtod(text.c_str() + at + tag.size(), nullptr);
}

// Simulated time a member's run has reached: the first field of the last row of its series.
double reached(const fs::path& run_dir) {
  const std::string l = last_line(run_dir / "series.csv");
  return l.empty() ? 0.0 : std::max(0.0, std::strtod(l.c_str(), nullptr));
}

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw io::IoError(args[0] + ": cannot start a member (" + std::strerror(rc) + ")");
  return pid;
}

void write_table(const fs::path& file, const io::Table& t) {
  io::SeriesWriter w(file, t.columns);
  for (const auto& r : t.rows) w.row(r);
}

io::JsonObject stats_json(const Stats& s) {
  io::JsonObject o;
  o.set("mean", s.mean).set("std", s.std).set("min", s.min).set("max", s.max).set("ci95", s.ci95);
  return o;
}

// The statistics of the completed members: ensemble.csv, bed_ensemble.csv, summary.json.
void reduce(const fs::path& dir, const scene::Case& c, const Settings& st, const std::vector<Member>& members,
            double wall) {
  std::vector<io::Table> series, beds;
  std::vector<std::string> names;
  for (const auto& m : members) {
    if (m.state != State::Completed) continue;
    const fs::path run = dir / "members" / m.name;
    series.push_back(io::read_table(run / "series.csv"));
    if (fs::exists(run / "bed.csv")) beds.push_back(io::read_table(run / "bed.csv"));
    names.push_back(m.name);
  }
  try {
    write_table(dir / "ensemble.csv", reduce_tables(series, names, 1, true));
    if (beds.size() == series.size() && !beds.empty()) write_table(dir / "bed_ensemble.csv", reduce_tables(beds, names, 2, false));
  } catch (const std::runtime_error& e) {
    throw io::IoError(dir.string() + ": the members' outputs do not line up: " + e.what());
  }
  io::JsonObject per_member;
  std::vector<std::string> excluded;
  for (const auto& m : members) {
    io::JsonObject o;
    o.set("seed", m.seed).set("state", state_name(m.state)).set("exit_code", m.exit_code).set("wall_seconds", m.wall_seconds);
    if (!m.message.empty() && m.state != State::Completed) o.set("message", m.message);
    if (m.state == State::Completed) {
      const io::Table& t = series[static_cast<std::size_t>(std::find(names.begin(), names.end(), m.name) - names.begin())];
      io::JsonObject fin;
      if (!t.rows.empty())
        for (std::size_t k = 0; k < t.columns.size(); ++k) fin.set(t.columns[k], t.rows.back()[k]);
      o.set("final", fin);
    } else {
      excluded.push_back(m.name);
    }
    per_member.set(m.name, o);
  }
  // The final value of every probe (and of the pick-up and resettlement counts).
  io::JsonObject final_stats;
  const io::Table& t0 = series.front();
  std::vector<std::string> wanted;
  for (const auto& p : c.probes) wanted.push_back(p.name);
  for (const char* k : {"n_pick_shear", "n_pick_impact", "n_pick_slump", "n_resettled"}) wanted.push_back(k);
  for (const auto& name : wanted) {
    const int col = t0.column(name);
    if (col < 0) continue;
    std::vector<double> v;
    for (const auto& t : series) v.push_back(t.rows.back()[static_cast<std::size_t>(col)]);
    final_stats.set(name, stats_json(stats_of(v)));
  }
  io::JsonObject s;
  s.set("case", c.name)
      .set("members", static_cast<long>(members.size()))
      .set("completed", static_cast<long>(series.size()))
      .set("excluded", excluded)
      .set("jitter", st.jitter)
      .set("time_end", st.time_end)
      .set("wall_seconds", wall)
      .set("final", final_stats)
      .set("member_results", per_member);
  io::write_text_atomic(dir / "summary.json", s.dump() + "\n");
}

}  // namespace

int run_ensemble(const EnsembleOptions& opt) {
  const fs::path dir = opt.out;
  Settings st;
  if (opt.resume) {
    st = read_settings(dir);
    if (!fs::exists(dir / "case.toml")) throw scene::CaseError("--resume " + dir.string() + ": no case.toml there");
    // Growing: members st.members+1..N run with their own seeds, so the grown ensemble is the
    // one that -n N would have run from the start.
    if (opt.members > 0 && opt.members < st.members)
      throw scene::CaseError("ensemble --resume " + dir.string() + " -n " + std::to_string(opt.members) + ": it has " +
                             std::to_string(st.members) + " members; an ensemble can grow, not shrink");
    if (opt.members > st.members) {
      st.members = opt.members;
      write_settings(dir, st);
    }
  } else {
    if (opt.members < 2) throw scene::CaseError("ensemble: -n " + std::to_string(opt.members) + ": expected at least 2 members");
    const scene::Case c = scene::load_case(opt.case_file, opt.sets);
    if (c.dry) throw scene::CaseError(opt.case_file.string() + ": dry granular cases have no seeded perturbation; an ensemble needs water");
    st.members = opt.members;
    st.jitter = c.jitter > 0 ? c.jitter : kEnsembleJitter;
    st.time_end = c.time_end;
    // Every member's case is valid before any member starts: the first and the last seed.
    for (int seed : {1, opt.members}) {
      auto sets = opt.sets;
      sets.push_back({"case.seed", std::to_string(seed)});
      char j[32];
      std::snprintf(j, sizeof j, "%.17g", st.jitter);
      sets.push_back({"particles.jitter", j});
      (void)scene::load_case(opt.case_file, sets);
    }
    prepare_output(dir);
    fs::create_directories(dir / "members");
    io::write_text_atomic(dir / "case.toml", c.resolved_toml);
    write_settings(dir, st);
  }
  const scene::Case c = scene::load_case(dir / "case.toml", {});
  std::vector<Member> members = read_members(dir, st.members);
  write_members(dir, members);

  const int cores = std::max(1, omp_get_num_procs());
  const int jobs = std::max(1, std::min(opt.jobs > 0 ? opt.jobs : cores, st.members));
  const int threads = opt.threads > 0 ? opt.threads : std::max(1, cores / jobs);
  char jitter[32];
  std::snprintf(jitter, sizeof jitter, "%.17g", st.jitter);
  const std::string exe = opt.exe.string();

  std::signal(SIGINT, on_ensemble_signal);
  std::signal(SIGTERM, on_ensemble_signal);
  const bool tty = !opt.quiet && isatty(STDERR_FILENO);
  const auto t0 = Clock::now();
  auto wall = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  const double total = st.members * st.time_end;
  double done_at_start = 0;
  for (const auto& m : members)
    done_at_start += finished(m.state) ? st.time_end : reached(dir / "members" / m.name);
  double last_progress = -1e9;
  bool interrupted = false;

  auto start = [&](Member& m) {
    const fs::path run = dir / "members" / m.name, log = dir / "members" / (m.name + ".log");
    std::vector<std::string> args{exe, "run"};
    if (fs::exists(run / "checkpoint.h5")) {
      args.insert(args.end(), {"--resume", run.string()});
    } else {
      fs::remove_all(run);  // a member killed before its first checkpoint: nothing to keep
      args.insert(args.end(), {(dir / "case.toml").string(), "--out", run.string(), "--set",
                               "case.seed=" + std::to_string(m.seed), "--set", std::string("particles.jitter=") + jitter});
    }
    args.insert(args.end(), {"--quiet", "--threads", std::to_string(threads)});
    m.pid = spawn(args, log);
    m.state = State::Running;
    write_members(dir, members);
  };
  auto finish = [&](Member& m, int status) {
    m.pid = -1;
    const fs::path run = dir / "members" / m.name;
    m.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    m.wall_seconds = summary_number(run / "summary.json", "wall_seconds");
    m.message = m.exit_code == kOk ? "" : last_line(dir / "members" / (m.name + ".log"));
    if (WIFSIGNALED(status)) m.message = "killed by signal " + std::to_string(WTERMSIG(status));
    m.state = m.exit_code == kOk           ? State::Completed
              : m.exit_code == kUnstable    ? State::Unstable
              : m.exit_code == kInterrupted ? State::Interrupted
                                            : State::Failed;
    // A member the ensemble itself stopped (SIGINT/SIGTERM) is interrupted however it ended:
    // one that had not yet set up its own handler dies of the signal.
    if (interrupted && m.state != State::Completed) m.state = State::Interrupted;
    if (m.state == State::Unstable || m.state == State::Failed)
      std::fprintf(stderr, "%sscour: ensemble: member %s (seed %d) %s (exit %d): %s; excluded from the statistics\n",
                   tty ? "\r" : "", m.name.c_str(), m.seed, state_name(m.state), m.exit_code, m.message.c_str());
    write_members(dir, members);
  };

  while (true) {
    int running = 0;
    for (auto& m : members) running += m.state == State::Running;
    if (!g_ensemble_stop)
      for (auto& m : members)
        if (running < jobs && !finished(m.state) && m.state != State::Running) {
          start(m);
          ++running;
        }
    if (running == 0) break;
    if (g_ensemble_stop && !interrupted) {
      interrupted = true;
      for (auto& m : members)
        if (m.state == State::Running) ::kill(m.pid, SIGTERM);
    }
    for (auto& m : members) {
      if (m.state != State::Running) continue;
      int status = 0;
      if (::waitpid(m.pid, &status, WNOHANG) == m.pid) finish(m, status);
    }
    const double w = wall();
    if (!opt.quiet && (tty ? w - last_progress > 0.5 : w - last_progress > c.output.progress_interval)) {
      last_progress = w;
      double done = 0;
      int completed = 0;
      for (const auto& m : members) {
        done += finished(m.state) ? st.time_end : reached(dir / "members" / m.name);
        completed += finished(m.state);
      }
      const double rate = (done - done_at_start) / std::max(w, 1e-9);
      std::fprintf(stderr, "%sensemble: %d of %d members done, %d running  %5.1f%%  ETA %s%s", tty ? "\r" : "", completed,
                   st.members, running, 100 * done / total, format_duration(rate > 0 ? (total - done) / rate : -1).c_str(),
                   tty ? "   " : "\n");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (tty) std::fprintf(stderr, "\n");
  write_members(dir, members);
  if (interrupted) {
    std::fprintf(stderr, "scour: ensemble interrupted; continue with scour ensemble --resume %s\n", dir.c_str());
    return kInterrupted;
  }
  int completed = 0;
  for (const auto& m : members) completed += m.state == State::Completed;
  if (completed < 2) {
    std::fprintf(stderr, "scour: ensemble: %d of %d members completed; statistics need at least two (members.csv says why)\n",
                 completed, st.members);
    return kUnstable;
  }
  reduce(dir, c, st, members, wall());
  if (!opt.quiet)
    std::fprintf(stderr, "scour: ensemble %s: %d of %d members completed in %.1f s; statistics in %s\n", c.name.c_str(),
                 completed, st.members, wall(), (dir / "ensemble.csv").c_str());
  return kOk;
}

}  // namespace scour::app
