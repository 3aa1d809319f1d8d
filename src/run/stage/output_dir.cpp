#include "dembond/output_dir.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <vector>

#include "dembond/output.hpp"
#include "dembond/run.hpp"

namespace dembond {

namespace fs = std::filesystem;

namespace {
struct Held {
    int fd = -1;
    int count = 0;
};
std::mutex g_mutex;
std::map<std::string, Held> g_held;  // canonical folder -> the lock this process holds on it

// KIND_NNNNN.vtp for the four datasets SnapshotWriter writes per frame
bool is_frame_name(const std::string& name) {
    for (const std::string kind : {"frame_", "bonds_", "contacts_", "cell_"}) {
        if (name.size() < kind.size() + 5 || name.rfind(kind, 0) != 0 || name.substr(name.size() - 4) != ".vtp") continue;
        const std::string digits = name.substr(kind.size(), name.size() - kind.size() - 4);
        return !digits.empty() && digits.find_first_not_of("0123456789") == std::string::npos;
    }
    return false;
}
bool is_plain_name(const std::string& name) {
    return !name.empty() && name != "." && name != ".." && name.find('/') == std::string::npos;
}
}  // namespace

OutputDirLock::OutputDirLock(const fs::path& dir) {
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(dir, ec);
    key_ = (ec ? fs::absolute(dir) : canonical).string();
    std::lock_guard lock(g_mutex);
    if (auto it = g_held.find(key_); it != g_held.end()) {
        ++it->second.count;
        return;
    }
    const fs::path file = dir / ".dembond.lock";
    // not through a link: the holder's process id is written into it (a link at the lock's
    // name had the file it pointed to, outside the folder, cut and overwritten)
    const int fd = open_output_file(file, O_RDWR | O_CREAT);
    if (fd < 0) throw std::runtime_error(fmt::format("cannot lock the output folder {}: {}: {}", dir.string(), file.string(),
                                                     output_error_reason(errno)));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        char buf[64] = {};
        const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
        ::close(fd);
        std::string holder = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
        while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
        if (err == EWOULDBLOCK)
            throw OutputDirBusy(fmt::format("the output folder {} is in use by another dembond run{}; wait for it, "
                                            "or give another folder with --out",
                                            dir.string(), holder.empty() ? "" : " (process " + holder + ")"));
        throw std::runtime_error(fmt::format("cannot lock the output folder {}: {}", dir.string(), std::strerror(err)));
    }
    // the holder's process id, for the message of a refused run (best effort)
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd, 0) == 0 && ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
    }
    g_held[key_] = {fd, 1};
}

OutputDirLock::~OutputDirLock() {
    std::lock_guard lock(g_mutex);
    auto it = g_held.find(key_);
    if (it == g_held.end() || --it->second.count > 0) return;
    ::close(it->second.fd);  // releases the flock
    g_held.erase(it);
}

bool claim_output_dir(const fs::path& dir, std::optional<OutputDirLock>& lock) {
    try {
        check_output_dir(dir);
        lock.emplace(dir);
        return true;
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        return false;
    }
}

void clear_previous_outputs(const fs::path& dir, const std::string& cluster_file) {
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(dir / "summary.json", ec))) return;  // not a run's folder
    std::vector<std::string> names = run_output_files();
    names.pop_back();  // summary.json, pushed back last below
    if (is_plain_name(cluster_file)) names.push_back(cluster_file);
    try {  // the old run's cluster report, if it named one
        std::ifstream in(dir / "summary.json");
        const nlohmann::json old = nlohmann::json::parse(in);
        if (old.contains("cluster_report") && old["cluster_report"].contains("file") &&
            old["cluster_report"]["file"].is_string() && is_plain_name(old["cluster_report"]["file"]))
            names.push_back(old["cluster_report"]["file"]);
    } catch (const std::exception&) {  // an unreadable summary: only the fixed names
    }
    names.push_back("summary.json");  // last: an interrupted clean-up is still found next time
    auto remove = [&](const fs::path& p) {
        std::error_code e;
        fs::remove(p, e);
        if (e) throw std::runtime_error(fmt::format("cannot remove the earlier run's {}: {}", p.string(), e.message()));
    };
    const fs::path snaps = dir / "snapshots";
    if (fs::is_directory(fs::symlink_status(snaps, ec))) {
        std::vector<fs::path> frames;
        for (const auto& e : fs::directory_iterator(snaps, ec)) {
            std::string name = e.path().filename().string();
            if (name.size() > 4 && name.substr(name.size() - 4) == ".tmp") name.resize(name.size() - 4);
            if (is_frame_name(name)) frames.push_back(e.path());
        }
        for (const auto& f : frames) remove(f);
        if (fs::is_empty(snaps, ec)) remove(snaps);
    }
    for (const auto& n : names) {
        remove(dir / (n + ".tmp"));
        remove(dir / n);
    }
}

std::string out_of_memory_message() {
    return "out of memory: the set-up or the run needs more memory than this process may have (the machine's, its "
           "cgroup's limit or ulimit -v); use fewer disks";
}

void check_output_dir(const std::filesystem::path& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error(fmt::format("cannot create the output folder {}: {}", dir.string(), ec.message()));
    // a file of our own (O_EXCL: never one that is there, or a link), written and synced, so
    // that a disk without room fails here, with the system's reason: a small write may
    // succeed and the space run out only at the sync
    const auto probe = dir / ".dembond-write-test";
    std::filesystem::remove(probe, ec);
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    int err = fd < 0 ? errno : 0;
    if (fd >= 0) {
        if (::write(fd, "ok", 2) != 2 || ::fsync(fd) != 0) err = errno ? errno : EIO;
        if (::close(fd) != 0 && err == 0) err = errno;
        std::filesystem::remove(probe, ec);
    }
    if (err != 0)
        throw std::runtime_error(
            fmt::format("cannot write into the output folder {}: {}", dir.string(), std::strerror(err)));
}

}  // namespace dembond
