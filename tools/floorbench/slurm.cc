#include "tools/floorbench/slurm.h"

#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>

#include "core/types.h"

extern char** environ;

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;

// Reads both pipes to their ends (a child blocked on a full pipe never exits).
void Drain(int out_fd, int err_fd, std::string* out, std::string* err) {
  pollfd fds[2] = {{out_fd, POLLIN, 0}, {err_fd, POLLIN, 0}};
  std::string* sinks[2] = {out, err};
  int open = 2;
  char buffer[4096];
  while (open > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      const ssize_t n = ::read(fds[i].fd, buffer, sizeof buffer);
      if (n > 0) {
        sinks[i]->append(buffer, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open;
      }
    }
  }
}

// A value inside single quotes for bash.
std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string Header(const std::string& name, const SlurmOptions& o, const std::string& workdir,
                   const std::string& output) {
  std::string h = "#!/bin/bash\n#SBATCH --job-name=" + name + "\n";
  h += "#SBATCH --chdir=" + workdir + "\n#SBATCH --output=" + output + "\n";
  h += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
  if (!o.partition.empty()) h += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time.empty()) h += "#SBATCH --time=" + o.time + "\n";
  return h + "set -euo pipefail\n";
}

std::string FirstLine(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  return line.empty() ? "no message" : line;
}

// "123_4|RUNNING" lines (squeue -r, sacct -P) into task -> state; "124|PENDING" is key -1.
void ParseStates(const std::string& text, const std::string& job,
                 std::map<int, std::string>* states) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t bar = line.find('|');
    if (bar == std::string::npos) continue;
    const std::string id = line.substr(0, bar);
    std::string state = line.substr(bar + 1);
    state = state.substr(0, state.find(' '));  // sacct: "CANCELLED by 0"
    if (id == job) {
      states->emplace(-1, state);
    } else if (id.rfind(job + "_", 0) == 0 && id.find('[') == std::string::npos) {
      states->emplace(std::atoi(id.c_str() + job.size() + 1), state);
    }
  }
}

}  // namespace

ProcessResult RunProcess(const std::vector<std::string>& argv) {
  ProcessResult result;
  int out_pipe[2], err_pipe[2];
  if (::pipe(out_pipe) != 0) return result;
  if (::pipe(err_pipe) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return result;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], STDERR_FILENO);
  for (int fd : {out_pipe[0], out_pipe[1], err_pipe[0], err_pipe[1]}) {
    posix_spawn_file_actions_addclose(&actions, fd);
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  Drain(out_pipe[0], err_pipe[0], &result.out, &result.err);
  if (spawned != 0) return result;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) result.code = WEXITSTATUS(status);
  return result;
}

bool OnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / program;
    if (::access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate)) return true;
  }
  return false;
}

void SlurmOptions::Check() const {
  // sbatch's forms: minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS.
  static const std::regex kTime(R"(\d+(:\d+){0,2}|\d+-\d+(:\d+){0,2}|UNLIMITED|INFINITE)");
  // std::regex recurses once a character: long strings are refused before it sees them.
  if (!time.empty() && (time.size() > 64 || !std::regex_match(time, kTime))) {
    throw OptionError("time", "'" + time + "' is none of minutes, MM:SS, HH:MM:SS, D-HH[:MM[:SS]]");
  }
  static const std::regex kPartition(R"([A-Za-z0-9_.,-]+)");
  if (!partition.empty() && (partition.size() > 256 || !std::regex_match(partition, kPartition))) {
    throw OptionError("partition", "'" + partition + "' is not a partition name");
  }
}

std::string ArrayScript(const ShardCommand& c, const SlurmOptions& o, const std::string& log_dir) {
  std::string s = Header("floorbench-sweep", o, c.workdir, log_dir + "/task-%A_%a.out");
  s += "# Shard $SLURM_ARRAY_TASK_ID of " + std::to_string(c.of) +
       " runs its rendering cells into a SQLite file of its own beside the database.\n";
  s += "exec " + Quote(c.binary) + " sweep " + Quote(c.spec) + " --db " + Quote(c.db) +
       " --scenes " + Quote(c.scenes) + " --shard \"$SLURM_ARRAY_TASK_ID\" --of " +
       std::to_string(c.of) + "\n";
  return s;
}

std::string MergeScript(const ShardCommand& c, const SlurmOptions& o, const std::string& log_dir) {
  SlurmOptions merge = o;
  merge.time.clear();  // a merge takes seconds: the cluster's default limit is enough
  std::string s = Header("floorbench-sweep-merge", merge, c.workdir, log_dir + "/merge-%j.out");
  s += "# Runs after every task of the array has ended, whatever its exit (afterany): folds the\n"
       "# complete cells of every shard into the database; sweep status shows what is missing.\n";
  s += "exec " + Quote(c.binary) + " sweep merge " + Quote(c.db) + "\n";
  return s;
}

std::string IndexList(const std::vector<int>& sorted) {
  std::string list;
  for (std::size_t i = 0; i < sorted.size();) {
    std::size_t j = i;
    while (j + 1 < sorted.size() && sorted[j + 1] == sorted[j] + 1) ++j;
    if (!list.empty()) list += ",";
    list += std::to_string(sorted[i]);
    if (j > i) list += "-" + std::to_string(sorted[j]);
    i = j + 1;
  }
  return list;
}

std::vector<std::string> ArraySubmitArgs(const std::vector<int>& shards,
                                         const std::string& script) {
  return {"sbatch", "--parsable", "--array=" + IndexList(shards), script};
}

std::vector<std::string> MergeSubmitArgs(const std::string& array_job, const std::string& script) {
  return {"sbatch", "--parsable", "--dependency=afterany:" + array_job, script};
}

std::string Sbatch(const std::vector<std::string>& args) {
  const ProcessResult run = RunProcess(args);
  const std::string id = run.out.substr(0, run.out.find_first_of(";\n"));
  if (run.code != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    std::string message = FirstLine(run.err.empty() ? run.out : run.err);
    if (message.rfind("sbatch: ", 0) == 0) message.erase(0, 8);
    throw InputError("sbatch: " + message);
  }
  return id;
}

nlohmann::json SlurmJob::ToJson() const {
  return {{"array_job", array_job}, {"merge_job", merge_job}, {"of", of}, {"shards", shards}};
}

SlurmJob SlurmJob::FromJson(const nlohmann::json& j) {
  SlurmJob job;
  job.array_job = j.value("array_job", "");
  job.merge_job = j.value("merge_job", "");
  job.of = j.value("of", 0);
  job.shards = j.value("shards", std::vector<int>{});
  return job;
}

std::optional<std::map<int, std::string>> JobStates(const std::string& job) {
  if (!OnPath("squeue")) return std::nullopt;
  std::map<int, std::string> states;
  const ProcessResult queue =
      RunProcess({"squeue", "-h", "-r", "--states=all", "-j", job, "-o", "%i|%T"});
  if (queue.code == 0) ParseStates(queue.out, job, &states);
  if (states.empty() && OnPath("sacct")) {  // forgotten by the controller: accounting, if kept
    const ProcessResult acct =
        RunProcess({"sacct", "-n", "-P", "-X", "-j", job, "-o", "JobID,State"});
    if (acct.code == 0) ParseStates(acct.out, job, &states);
  }
  return states;
}

bool IsActiveState(const std::string& state) {
  for (const char* active :
       {"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "SUSPENDED", "REQUEUED", "REQUEUE_HOLD",
        "REQUEUE_FED", "RESIZING", "STOPPED", "SIGNALING", "STAGE_OUT"}) {
    if (state == active) return true;
  }
  return false;
}

}  // namespace floorbench::cli
