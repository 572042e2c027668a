// Who is writing: pid, host, and a token (boot id + process start time) that tells a live
// writer from an unrelated process that happens to have been given the same pid later.
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <sstream>
#include <string>

#include "store/records.hpp"

namespace rockdem::store {

namespace {

std::string host_name() {
    char buf[256] = {};
    if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
    return buf;
}

std::string boot_id() {
    std::ifstream in("/proc/sys/kernel/random/boot_id");
    std::string id;
    std::getline(in, id);
    return id;
}

/// Field 22 of /proc/<pid>/stat: start time in clock ticks after boot; empty if unreadable
/// or if the process is a zombie (dead, only not yet reaped by its parent).
std::string start_time(int64_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    if (!std::getline(in, line)) return {};
    // The command name (field 2) is in parentheses and may contain spaces: skip past it.
    auto close = line.rfind(')');
    if (close == std::string::npos) return {};
    std::istringstream rest(line.substr(close + 2));
    std::string field;
    for (int k = 3; k <= 22; ++k) {
        if (!(rest >> field)) return {};
        if (k == 3 && (field == "Z" || field == "X")) return {};
    }
    return field;
}

std::string token_of(int64_t pid) {
    auto start = start_time(pid);
    if (start.empty()) return {};
    return boot_id() + ":" + start;  // a reboot restarts the tick count: the boot id tells
}

}  // namespace

ProcessIdentity current_process() {
    ProcessIdentity me;
    me.pid = static_cast<int64_t>(getpid());
    me.host = host_name();
    me.token = token_of(me.pid);
    return me;
}

bool is_alive(const ProcessIdentity& who) {
    if (who.pid <= 0 || who.host != host_name()) return false;
    // Without /proc (token empty) fall back to the signal-0 probe.
    if (who.token.empty()) {
        return kill(static_cast<pid_t>(who.pid), 0) == 0 || errno == EPERM;
    }
    return token_of(who.pid) == who.token;
}

}  // namespace rockdem::store
