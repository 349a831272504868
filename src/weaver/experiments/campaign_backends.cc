#include "weaver/experiments/campaign_backends.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

namespace weaver::experiments {

namespace fs = std::filesystem;

namespace {

/// Quotes a word for a POSIX shell.
std::string ShellQuote(const std::string& word) {
  std::string out = "'";
  for (char c : word) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

/// Starts `weaver run` for one entry with stderr into its run.log; returns the child's pid.
pid_t StartRun(const fs::path& dir, const CampaignEntry& entry, const std::string& self) {
  ClearEntry(dir, entry);
  const std::string log = (EntryDir(dir, entry) / "run.log").string();
  std::vector<std::string> args = RunArguments(dir, entry);
  args.insert(args.begin(), self);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDERR_FILENO);
      dup2(fd, STDOUT_FILENO);
      close(fd);
    }
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    // A run dies with its campaign (even one killed with -9), so that no orphan writes into a
    // directory that --resume is about to run again.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() == 1) _exit(127);
    execv(self.c_str(), argv.data());
    _exit(127);
  }
  if (pid < 0) throw std::runtime_error("fork failed: cannot start run " + entry.id);
  return pid;
}

/// Runs a command, capturing its stdout and stderr; returns the wait status.
int Capture(const std::vector<std::string>& args, std::string* out, std::string* err) {
  int out_pipe[2], err_pipe[2];
  if (pipe(out_pipe) != 0 || pipe(err_pipe) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out_pipe[1], STDOUT_FILENO);
    dup2(err_pipe[1], STDERR_FILENO);
    close(out_pipe[0]);
    close(err_pipe[0]);
    std::vector<std::string> copy = args;
    std::vector<char*> argv;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    std::fprintf(stderr, "cannot execute %s: %s", args[0].c_str(), std::strerror(errno));
    _exit(127);
  }
  close(out_pipe[1]);
  close(err_pipe[1]);
  const auto drain = [](int fd, std::string* s) {
    char buf[4096];
    ssize_t n;
    while ((n = read(fd, buf, sizeof(buf))) > 0) s->append(buf, static_cast<std::size_t>(n));
    close(fd);
  };
  drain(out_pipe[0], out);
  drain(err_pipe[0], err);
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

/// Whether `program` names an executable file, directly or on PATH.
bool Executable(const std::string& program) {
  if (program.find('/') != std::string::npos) return access(program.c_str(), X_OK) == 0;
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string d;
  while (std::getline(ss, d, ':')) {
    if (!d.empty() && access((fs::path(d) / program).c_str(), X_OK) == 0) return true;
  }
  return false;
}

}  // namespace

std::string SelfExecutable() { return fs::read_symlink("/proc/self/exe").string(); }

std::size_t RunLocal(const fs::path& dir, const Campaign& campaign,
                     const std::vector<std::size_t>& indices, int jobs,
                     const std::atomic<bool>* interrupted) {
  const std::string self = SelfExecutable();
  std::size_t next = 0, done = 0;
  std::map<pid_t, std::size_t> running;
  bool signalled = false;
  while (next < indices.size() || !running.empty()) {
    while (!*interrupted && next < indices.size() && static_cast<int>(running.size()) < jobs) {
      const std::size_t idx = indices[next++];
      running[StartRun(dir, campaign.entries[idx], self)] = idx;
    }
    std::fprintf(stderr, "\r[campaign %s] %zu / %zu runs done (%zu running)   ",
                 campaign.scenario.c_str(), done, indices.size(), running.size());
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno != EINTR) break;
      if (*interrupted && !signalled) {
        for (const auto& [p, idx] : running) kill(p, SIGTERM);
        signalled = true;
      }
      continue;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    // A run stopped by our own SIGTERM is left without an exit code: it is missing, and
    // --resume runs it again.
    if (!(signalled && WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM)) {
      WriteExitCode(dir, campaign.entries[it->second], status);
      ++done;
    }
    running.erase(it);
  }
  std::fprintf(stderr, "\n");
  return done;
}

std::string SlurmScript(const fs::path& dir, const Campaign& campaign,
                        const std::vector<std::size_t>& indices, const SlurmOptions& o,
                        const std::string& weaver_binary) {
  const fs::path abs_dir = fs::absolute(dir).lexically_normal();
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Weaver campaign '" << campaign.scenario << "': " << indices.size()
    << " runs as a Slurm job array (generated by weaver experiment --backend slurm).\n"
    << "# Array task k runs one manifest entry with `weaver run` and records its exit code.\n"
    << "#SBATCH --job-name=" << o.job_name << "\n"
    << "#SBATCH --output=" << (abs_dir / "slurm" / "task-%A_%a.log").string() << "\n"
    << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n"
    << "#SBATCH --mem=" << o.mem_mb << "\n"
    << "#SBATCH --time=" << o.time << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  s << "#SBATCH --array=0-" << (indices.empty() ? 0 : indices.size() - 1);
  if (o.throttle > 0) s << "%" << o.throttle;
  s << "\n\nset -u\nweaver=" << ShellQuote(weaver_binary) << "\n"
    << "case \"$SLURM_ARRAY_TASK_ID\" in\n";
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const CampaignEntry& e = campaign.entries[indices[k]];
    const fs::path entry_dir = EntryDir(abs_dir, e);
    s << "  " << k << ")\n    dir=" << ShellQuote(entry_dir.string()) << "\n"
      << "    rm -rf \"$dir\" && mkdir -p \"$dir\"\n    \"$weaver\"";
    for (const auto& a : RunArguments(abs_dir, e)) s << " " << ShellQuote(a);
    s << " > \"$dir/run.log\" 2>&1\n    code=$?\n    ;;\n";
  }
  s << "  *)\n    echo \"no entry for array task $SLURM_ARRAY_TASK_ID\" >&2\n    exit 2\n"
    << "    ;;\nesac\n"
    << "# Exit code as the local backend writes it (128+N means killed by signal N).\n"
    << "if [ \"$code\" -gt 128 ]; then echo \"signal $((code - 128))\" > \"$dir/exit_code.tmp\"; "
    << "else echo \"$code\" > \"$dir/exit_code.tmp\"; fi\n"
    << "mv \"$dir/exit_code.tmp\" \"$dir/exit_code\"\n"
    << "exit \"$code\"\n";
  return s.str();
}

std::string SubmitSlurm(const fs::path& dir, const Campaign& campaign,
                        const std::vector<std::size_t>& indices, const SlurmOptions& o) {
  if (!Executable(o.sbatch)) {
    throw std::runtime_error("Slurm backend: '" + o.sbatch +
                             "' not found (install slurm-wlm's client, or run on a cluster "
                             "login node; --backend local runs here)");
  }
  if (indices.empty()) throw std::runtime_error("Slurm backend: nothing to submit");
  const fs::path slurm_dir = dir / "slurm";
  fs::create_directories(slurm_dir);
  int n = 0;
  while (fs::exists(slurm_dir / ("submit-" + std::to_string(n) + ".sbatch"))) ++n;
  const fs::path script = slurm_dir / ("submit-" + std::to_string(n) + ".sbatch");
  {
    std::ofstream out(script);
    out << SlurmScript(dir, campaign, indices, o, SelfExecutable());
    if (!out) throw std::runtime_error("cannot write " + script.string());
  }
  for (std::size_t idx : indices) ClearEntry(dir, campaign.entries[idx]);
  std::string out, err;
  const int status = Capture({o.sbatch, "--parsable", script.string()}, &out, &err);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    while (!err.empty() && std::isspace(static_cast<unsigned char>(err.back()))) err.pop_back();
    throw std::runtime_error("Slurm rejected the submission of " + script.string() + ": " +
                             (err.empty() ? "sbatch failed" : err));
  }
  std::string job = out.substr(0, out.find_first_of(";\n"));
  // Record the submission next to the script (what --collect reports and docs refer to).
  std::ofstream(slurm_dir / ("submit-" + std::to_string(n) + ".jobid")) << job << "\n";
  return job;
}

}  // namespace weaver::experiments
