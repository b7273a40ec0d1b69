// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// `chimera serve` as a subprocess on a free loopback port (--port 0, address read from its --json
// line), stopped with SIGTERM; and raw HTTP requests that reach the server byte for byte (a client
// library may normalize "..", which would hide what the server does with it).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

extern char** environ;

namespace chimera::test {

class StudioProcess {
 public:
  // Starts the server; ok() tells whether it printed its address within the timeout.
  StudioProcess(const std::filesystem::path& repo, const std::filesystem::path& web, std::vector<std::string> extra = {}) {
    int fds[2];
    if (::pipe(fds) != 0) return;
    std::vector<std::string> argv = {CHIMERA_EXE, "serve", "--repo", repo.string(), "--port", "0", "--json",
                                     "--web", web.string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    if (posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    ::close(fds[1]);
    std::string line;
    char c;
    while (pid_ > 0 && ::read(fds[0], &c, 1) == 1 && c != '\n') line += c;
    ::close(fds[0]);
    line_ = line;
    try {
      const auto j = nlohmann::json::parse(line);
      port_ = j.at("port").get<int>();
    } catch (const std::exception&) {
      port_ = -1;
    }
  }
  ~StudioProcess() { stop(); }
  StudioProcess(const StudioProcess&) = delete;
  StudioProcess& operator=(const StudioProcess&) = delete;

  bool ok() const { return pid_ > 0 && port_ > 0; }
  int port() const { return port_; }
  // The whole line the server printed once listening (--json).
  const std::string& listening_line() const { return line_; }
  // SIGKILL, as a crash or the OOM killer would; waits for the process.
  void kill_hard() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  // Sends SIGTERM and waits; returns the exit code (-1 when it had to be killed or died by a signal).
  int stop() {
    if (pid_ <= 0) return -1;
    ::kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 100; ++i) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return -1;
  }

 private:
  pid_t pid_ = -1;
  int port_ = -1;
  std::string line_;
};

struct RawResponse {
  int status = -1;
  std::string head;  // status line and headers
  std::string body;
};

// Sends "METHOD target HTTP/1.1" exactly as given, with `body`, and reads the whole answer
// (Connection: close). extra_headers: more header lines, each ending in "\r\n"; host: the Host
// header's value (default: the address the server listens on; "-": no Host header at all).
inline RawResponse raw_request(int port, const std::string& method, const std::string& target, const std::string& body,
                               const std::string& extra_headers = "", const std::string& host = "") {
  RawResponse r;
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  if (s < 0) return r;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(s);
    return r;
  }
  const std::string host_line =
      host == "-" ? "" : "Host: " + (host.empty() ? "127.0.0.1:" + std::to_string(port) : host) + "\r\n";
  const std::string req = method + " " + target + " HTTP/1.1\r\n" + host_line + extra_headers +
                          "Content-Length: " + std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
  for (size_t sent = 0; sent < req.size();) {
    const ssize_t k = ::send(s, req.data() + sent, req.size() - sent, MSG_NOSIGNAL);
    if (k <= 0) break;
    sent += static_cast<size_t>(k);
  }
  std::string all;
  char buf[4096];
  for (ssize_t n; (n = ::recv(s, buf, sizeof buf, 0)) > 0;) all.append(buf, static_cast<size_t>(n));
  ::close(s);
  if (all.compare(0, 9, "HTTP/1.1 ") == 0 && all.size() >= 12) r.status = std::atoi(all.substr(9, 3).c_str());
  const size_t at = all.find("\r\n\r\n");
  if (at != std::string::npos) {
    r.head = all.substr(0, at);
    r.body = all.substr(at + 4);
  }
  return r;
}

inline RawResponse raw_get(int port, const std::string& target, const std::string& extra_headers = "",
                           const std::string& host = "", const std::string& method = "GET") {
  return raw_request(port, method, target, "", extra_headers, host);
}

}  // namespace chimera::test
