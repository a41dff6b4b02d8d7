#include "cluster/mpi_session.h"

#include <fmt/format.h>
#include <mpi.h>

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "core/subprocess.h"

namespace auvtrack {

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// Message kinds (MPI tags).
enum Tag : int {
  kJob = 1,        // coordinator → worker: {"slot", "args", "log"}
  kStop = 2,       // coordinator → worker: {"slot"}: SIGTERM that job
  kExit = 3,       // coordinator → worker: the experiment is over
  kPing = 4,       // coordinator → worker: still here
  kHeartbeat = 5,  // worker → coordinator: still here
  kDone = 6,       // worker → coordinator: {"slot", "exit_status"}
};
constexpr auto kHeartbeatPeriod = 1s;
// A worker's trainings die with it, at once: a dead worker cannot wait for a SIGTERM'd training
// to finish its episode, and the last periodic checkpoint (at an episode's end) resumes exactly
// as if the run had never stopped, so the run handed out again ends as the one never lost.
constexpr int kWorkerDeathSignal = SIGKILL;
constexpr auto kCoordinatorPeriod = 20ms;
constexpr auto kWorkerPeriod = 50ms;

struct Message {
  int source = 0;
  int tag = 0;
  std::string text;
};

// False when MPI reports an error (the destination is gone).
bool send_text(int destination, int tag, const std::string& text) {
  return MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, destination, tag,
                  MPI_COMM_WORLD) == MPI_SUCCESS;
}

// One message waiting from `source`, if any.
std::optional<Message> receive_pending(int source) {
  int flag = 0;
  MPI_Status status;
  if (MPI_Iprobe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status) != MPI_SUCCESS || !flag) {
    return std::nullopt;
  }
  int count = 0;
  MPI_Get_count(&status, MPI_CHAR, &count);
  Message m{status.MPI_SOURCE, status.MPI_TAG, std::string(static_cast<std::size_t>(count), '\0')};
  if (MPI_Recv(m.text.data(), count, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE) != MPI_SUCCESS) {
    return std::nullopt;
  }
  return m;
}

std::vector<std::string> with_executable(const std::filesystem::path& executable,
                                         const std::vector<std::string>& args) {
  std::vector<std::string> argv{executable.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Coordinator (rank 0)

class MpiSession::Coordinator final : public JobLauncher,
                                      public std::enable_shared_from_this<Coordinator> {
 public:
  Coordinator(int size, MpiSessionOptions options) : options_(std::move(options)) {
    const Clock::time_point now = Clock::now();
    ranks_.resize(static_cast<std::size_t>(size));
    for (RankState& r : ranks_) r.last_heard = now;
    for (int r = 0; r < size; ++r) {
      for (int k = 0; k < options_.slots_per_rank; ++k) slots_.push_back({r, k, false});
    }
    thread_ = std::thread([this] { communicate(); });
  }
  ~Coordinator() override { shutdown(); }

  int slots() const override { return static_cast<int>(slots_.size()); }

  std::unique_ptr<LaunchedJob> start(const std::vector<std::string>& args,
                                     const std::filesystem::path& log_file) override;

  std::vector<std::string> status_lines() const override {
    std::vector<std::string> lines;
    for (std::size_t r = 0; r < ranks_.size(); ++r) lines.push_back(rank_line(static_cast<int>(r)));
    return lines;
  }
  // "rank 2: 5 done, 1 running, 0 failed, 0 lost"
  std::string rank_line(int rank) const {
    std::lock_guard lock(mutex_);
    const RankState& s = ranks_[static_cast<std::size_t>(rank)];
    return fmt::format("rank {}: {} done, {} running, {} failed, {} lost{}", rank, s.done,
                       s.running, s.failed, s.lost_jobs, s.lost ? " (rank lost)" : "");
  }

  bool any_rank_lost() const {
    std::lock_guard lock(mutex_);
    for (const RankState& r : ranks_) {
      if (r.lost) return true;
    }
    return false;
  }

  // Sends the live workers kExit and ends the communication thread.
  void shutdown() {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      stopping_ = true;
    }
    if (thread_.joinable()) thread_.join();
  }

  // A job on rank 0 or a worker ended with `end` (a worker's kDone, or rank 0's child).
  void record_end(int slot, const JobEnd& end) {
    std::lock_guard lock(mutex_);
    RankState& r = ranks_[static_cast<std::size_t>(slots_[static_cast<std::size_t>(slot)].rank)];
    --r.running;
    ++(end.exit_status == 0 ? r.done : r.failed);
    slots_[static_cast<std::size_t>(slot)].busy = false;
    slot_freed_.notify_all();
  }
  void request_stop(int slot) {
    std::lock_guard lock(mutex_);
    const Slot& s = slots_[static_cast<std::size_t>(slot)];
    outbox_.push_back({s.rank, kStop, nlohmann::json{{"slot", s.index}}.dump()});
  }

 private:
  struct Slot {
    int rank;
    int index;  // on its rank
    bool busy;
  };
  struct RankState {
    Clock::time_point last_heard;
    bool lost = false;
    int done = 0, running = 0, failed = 0, lost_jobs = 0;
  };
  struct Outgoing {
    int destination;
    int tag;
    std::string text;
  };
  // What a worker's job handle watches; set by the communication thread.
  struct RemoteState {
    std::optional<JobEnd> end;
  };
  class LocalJob;
  class RemoteJob;

  void communicate();
  void handle(const Message& m, Clock::time_point now);
  void mark_lost(int rank);  // mutex_ held

  MpiSessionOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable slot_freed_;
  std::vector<Slot> slots_;
  std::vector<RankState> ranks_;
  // Running jobs of the workers by (rank, slot index on that rank).
  std::map<std::pair<int, int>, std::shared_ptr<RemoteState>> remote_;
  std::deque<Outgoing> outbox_;
  bool stopping_ = false;
  std::thread thread_;
};

class MpiSession::Coordinator::LocalJob final : public LaunchedJob {
 public:
  LocalJob(std::shared_ptr<Coordinator> owner, int slot, ChildProcess child)
      : owner_(std::move(owner)), slot_(slot), child_(std::move(child)) {}
  ~LocalJob() override {
    if (!ended_) {  // abandoned while it runs (an error elsewhere): stop it, free the slot
      child_.signal(SIGTERM);
      owner_->record_end(slot_, {true, child_.wait()});
    }
  }
  std::optional<JobEnd> poll() override {
    if (ended_) return end_;
    const std::optional<int> code = child_.poll();
    if (!code) return std::nullopt;
    ended_ = true;
    end_ = {true, *code};
    owner_->record_end(slot_, end_);
    return end_;
  }
  void request_stop() override { child_.signal(SIGTERM); }
  std::string place() const override { return "rank 0"; }
  std::string place_summary() const override { return owner_->rank_line(0); }

 private:
  std::shared_ptr<Coordinator> owner_;
  int slot_;
  ChildProcess child_;
  bool ended_ = false;
  JobEnd end_;
};

class MpiSession::Coordinator::RemoteJob final : public LaunchedJob {
 public:
  RemoteJob(std::shared_ptr<Coordinator> owner, int slot, int rank,
            std::shared_ptr<RemoteState> state)
      : owner_(std::move(owner)), slot_(slot), rank_(rank), state_(std::move(state)) {}
  ~RemoteJob() override {
    // Abandoned while it runs (an error elsewhere): the worker stops it; its kDone frees the
    // slot.
    std::lock_guard lock(owner_->mutex_);
    if (!state_->end) {
      const Slot& s = owner_->slots_[static_cast<std::size_t>(slot_)];
      owner_->outbox_.push_back({s.rank, kStop, nlohmann::json{{"slot", s.index}}.dump()});
    }
  }
  std::optional<JobEnd> poll() override {
    std::lock_guard lock(owner_->mutex_);
    return state_->end;
  }
  void request_stop() override { owner_->request_stop(slot_); }
  std::string place() const override { return fmt::format("rank {}", rank_); }
  std::string place_summary() const override { return owner_->rank_line(rank_); }

 private:
  std::shared_ptr<Coordinator> owner_;
  int slot_;
  int rank_;
  std::shared_ptr<RemoteState> state_;
};

std::unique_ptr<LaunchedJob> MpiSession::Coordinator::start(const std::vector<std::string>& args,
                                                            const std::filesystem::path& log_file) {
  std::unique_lock lock(mutex_);
  int chosen = -1;
  slot_freed_.wait(lock, [&] {
    for (std::size_t k = 0; k < slots_.size(); ++k) {
      if (!slots_[k].busy && !ranks_[static_cast<std::size_t>(slots_[k].rank)].lost) {
        chosen = static_cast<int>(k);
        return true;
      }
    }
    return false;
  });
  Slot& slot = slots_[static_cast<std::size_t>(chosen)];
  slot.busy = true;
  ++ranks_[static_cast<std::size_t>(slot.rank)].running;
  if (slot.rank == 0) {
    lock.unlock();
    try {
      ChildProcess child =
          ChildProcess::start(with_executable(options_.executable, args), log_file);
      return std::make_unique<LocalJob>(shared_from_this(), chosen, std::move(child));
    } catch (...) {
      lock.lock();
      slot.busy = false;
      --ranks_[0].running;
      ++ranks_[0].failed;
      slot_freed_.notify_all();
      throw;
    }
  }
  auto state = std::make_shared<RemoteState>();
  remote_[{slot.rank, slot.index}] = state;
  outbox_.push_back({slot.rank, kJob,
                     nlohmann::json{{"slot", slot.index},
                                    {"args", args},
                                    {"log", log_file.string()},
                                    {"cwd", std::filesystem::current_path().string()}}
                         .dump()});
  return std::make_unique<RemoteJob>(shared_from_this(), chosen, slot.rank, std::move(state));
}

void MpiSession::Coordinator::mark_lost(int rank) {
  RankState& r = ranks_[static_cast<std::size_t>(rank)];
  if (r.lost) return;
  r.lost = true;
  for (auto it = remote_.begin(); it != remote_.end();) {
    if (it->first.first == rank) {
      it->second->end = JobEnd{false, 0};
      --r.running;
      ++r.lost_jobs;
      it = remote_.erase(it);
    } else {
      ++it;
    }
  }
  slot_freed_.notify_all();
}

void MpiSession::Coordinator::handle(const Message& m, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  RankState& r = ranks_[static_cast<std::size_t>(m.source)];
  if (r.lost) return;  // its jobs were handed out again
  r.last_heard = now;
  if (m.tag != kDone) return;
  int index = 0;
  JobEnd end;
  try {
    const nlohmann::json done = nlohmann::json::parse(m.text);
    index = done.at("slot").get<int>();
    end = {true, done.at("exit_status").get<int>()};
  } catch (const nlohmann::json::exception&) {
    return;  // not a message of this protocol
  }
  const auto it = remote_.find({m.source, index});
  if (it == remote_.end()) return;
  it->second->end = end;
  remote_.erase(it);
  --r.running;
  ++(end.exit_status == 0 ? r.done : r.failed);
  for (Slot& s : slots_) {
    if (s.rank == m.source && s.index == index) s.busy = false;
  }
  slot_freed_.notify_all();
}

void MpiSession::Coordinator::communicate() {
  Clock::time_point last_ping = Clock::now() - kHeartbeatPeriod;
  const auto timeout = std::chrono::duration<double>(options_.rank_timeout_s);
  const int size = static_cast<int>(ranks_.size());
  for (;;) {
    std::deque<Outgoing> outgoing;
    bool stopping = false;
    {
      std::lock_guard lock(mutex_);
      outgoing.swap(outbox_);
      stopping = stopping_;
    }
    for (const Outgoing& o : outgoing) {
      bool lost = false;
      {
        std::lock_guard lock(mutex_);
        lost = ranks_[static_cast<std::size_t>(o.destination)].lost;
      }
      if (!lost && !send_text(o.destination, o.tag, o.text)) {
        std::lock_guard lock(mutex_);
        mark_lost(o.destination);
      }
    }
    Clock::time_point now = Clock::now();
    while (const std::optional<Message> m = receive_pending(MPI_ANY_SOURCE)) handle(*m, now);
    bool any_lost = false;
    if (stopping) {
      std::lock_guard lock(mutex_);
      for (const RankState& r : ranks_) any_lost = any_lost || r.lost;
    }
    now = Clock::now();
    const bool ping = now - last_ping >= kHeartbeatPeriod;
    if (ping) last_ping = now;
    for (int r = 1; r < size; ++r) {
      std::lock_guard lock(mutex_);
      RankState& state = ranks_[static_cast<std::size_t>(r)];
      if (state.lost) continue;
      if (now - state.last_heard > timeout) {
        mark_lost(r);
      } else if (stopping) {
        send_text(r, kExit, nlohmann::json{{"finalize", !any_lost}}.dump());
      } else if (ping && !send_text(r, kPing, "{}")) {
        mark_lost(r);
      }
    }
    if (stopping) return;
    std::this_thread::sleep_for(kCoordinatorPeriod);
  }
}

// ---------------------------------------------------------------------------------------------
// Session

MpiSession::MpiSession(MpiSessionOptions options) : options_(std::move(options)) {
  if (options_.slots_per_rank < 1) {
    throw std::invalid_argument("MPI launcher: slots per rank must be >= 1");
  }
  if (!(options_.rank_timeout_s > 0.0)) {
    throw std::invalid_argument("MPI launcher: the rank timeout must be > 0 s");
  }
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) {
    throw std::runtime_error("MPI_Init_thread failed: cannot start the MPI launcher");
  }
  // Errors come back as return codes: a lost rank must not abort the others.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw std::runtime_error(
        "the MPI library does not support MPI_THREAD_SERIALIZED, which the launcher needs");
  }
  if (rank_ == 0) coordinator_ = std::make_shared<Coordinator>(size_, options_);
}

MpiSession::~MpiSession() {
  if (coordinator_) {
    coordinator_->shutdown();
    finalize_ = !coordinator_->any_rank_lost();
  }
  coordinator_.reset();
  // MPI_Finalize synchronizes with every rank, and Open MPI's waits for a lost one forever
  // (seen with 4.1 under --enable-recovery): once a rank is lost, every rank leaves without it.
  if (finalize_) MPI_Finalize();
}

std::shared_ptr<JobLauncher> MpiSession::launcher() {
  if (!coordinator_) throw std::logic_error("MpiSession::launcher: not the coordinator");
  return coordinator_;
}

void MpiSession::serve() {
  if (coordinator_) throw std::logic_error("MpiSession::serve: the coordinator serves no jobs");
  std::map<int, ChildProcess> children;  // by slot
  const auto stop_children = [&] {
    for (auto& [slot, child] : children) child.signal(SIGTERM);
    for (auto& [slot, child] : children) child.wait();
    children.clear();
  };
  const auto timeout = std::chrono::duration<double>(options_.rank_timeout_s);
  Clock::time_point last_heard = Clock::now();
  Clock::time_point last_beat = last_heard - kHeartbeatPeriod;
  for (;;) {
    while (const std::optional<Message> m = receive_pending(0)) {
      last_heard = Clock::now();
      if (m->tag == kExit) {
        stop_children();
        try {
          finalize_ = nlohmann::json::parse(m->text).at("finalize").get<bool>();
        } catch (const nlohmann::json::exception&) {
          finalize_ = false;
        }
        return;
      }
      if (m->tag == kJob) {
        const nlohmann::json job = nlohmann::json::parse(m->text);
        const int slot = job.at("slot").get<int>();
        // Paths in the job are the coordinator's: relative ones hold in its working directory
        // (on the shared filesystem).
        const std::filesystem::path cwd = job.at("cwd").get<std::string>();
        const std::filesystem::path log = job.at("log").get<std::string>();
        try {
          children.emplace(
              slot,
              ChildProcess::start(with_executable(options_.executable,
                                                  job.at("args").get<std::vector<std::string>>()),
                                  log, cwd, kWorkerDeathSignal));
        } catch (const std::exception& e) {
          std::ofstream(cwd / log, std::ios::app) << fmt::format("rank {}: {}\n", rank_, e.what());
          send_text(0, kDone, nlohmann::json{{"slot", slot}, {"exit_status", 127}}.dump());
        }
      } else if (m->tag == kStop) {
        const auto it = children.find(nlohmann::json::parse(m->text).at("slot").get<int>());
        if (it != children.end()) it->second.signal(SIGTERM);
      }
    }
    for (auto it = children.begin(); it != children.end();) {
      if (const std::optional<int> code = it->second.poll()) {
        send_text(0, kDone, nlohmann::json{{"slot", it->first}, {"exit_status", *code}}.dump());
        it = children.erase(it);
      } else {
        ++it;
      }
    }
    const Clock::time_point now = Clock::now();
    if (now - last_beat >= kHeartbeatPeriod) {
      send_text(0, kHeartbeat, "{}");
      last_beat = now;
    }
    if (now - last_heard > timeout) {
      stop_children();
      finalize_ = false;
      throw std::runtime_error(fmt::format(
          "rank {}: the coordinator (rank 0) has not been heard from for {} s; this rank's "
          "trainings were stopped (they keep their checkpoints)",
          rank_, options_.rank_timeout_s));
    }
    std::this_thread::sleep_for(kWorkerPeriod);
  }
}

}  // namespace auvtrack
