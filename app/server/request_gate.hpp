// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Who may talk to the studio, decided before any route runs (studio.cpp asks; no cpp-httplib here):
// the Host header must name this server (an allow-list, on every address, so that a DNS name
// rebound to the studio's address reads nothing), an Origin header must be one of those hosts
// (a page elsewhere cannot post to it), and when the studio has a token every API request must
// carry it (`Authorization: Bearer TOKEN` or the cookie the page's `/?token=TOKEN` sets).
#include <set>
#include <string>
#include <vector>

namespace chimera::studio {

// 127.0.0.0/8, ::1 and localhost: the addresses only this machine reaches.
bool is_loopback_host(const std::string& host);

// 32 lower-case hex digits from the system's random source (`chimera serve --token auto`).
std::string generate_token();

class RequestGate {
 public:
  // bind_host, port: where the server listens. extra_hosts: more names clients may use (--allow-host).
  // token: empty for none (loopback only; run_studio refuses another address without one).
  RequestGate(const std::string& bind_host, int port, const std::vector<std::string>& extra_hosts, std::string token);

  // "" when the request may proceed; otherwise why not (HTTP 403).
  std::string refuse_host(bool has_host, const std::string& host) const;
  std::string refuse_origin(const std::string& origin) const;
  // Whether an API request carries the token (always true without one). authorization: the
  // Authorization header; cookie: the Cookie header.
  bool authorized(const std::string& authorization, const std::string& cookie) const;
  bool has_token() const { return !token_.empty(); }
  bool token_matches(const std::string& given) const;
  // The cookie that /?token= sets, and its name (per port: cookies do not tell ports apart).
  std::string cookie_name() const;
  std::string set_cookie_value() const;
  const std::set<std::string>& allowed_hosts() const { return allowed_; }

 private:
  std::set<std::string> allowed_;  // "name:port", lower case
  std::string token_;
  int port_;
};

}  // namespace chimera::studio
