// SPDX-License-Identifier: GPL-3.0-or-later
#include "request_gate.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <random>

namespace chimera::studio {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool wildcard(const std::string& host) { return host.empty() || host == "0.0.0.0" || host == "::" || host == "[::]"; }

// How a client writes an address in a Host header: IPv6 in brackets.
std::string host_form(const std::string& h) {
  return h.find(':') != std::string::npos && h.front() != '[' ? "[" + h + "]" : h;
}

// Every address of this machine's interfaces, for a server bound to all of them.
std::vector<std::string> interface_addresses() {
  std::vector<std::string> out;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return out;
  for (ifaddrs* a = list; a; a = a->ifa_next) {
    if (!a->ifa_addr || !(a->ifa_flags & IFF_UP)) continue;
    char buf[INET6_ADDRSTRLEN] = {0};
    if (a->ifa_addr->sa_family == AF_INET)
      inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(a->ifa_addr)->sin_addr, buf, sizeof buf);
    else if (a->ifa_addr->sa_family == AF_INET6)
      inet_ntop(AF_INET6, &reinterpret_cast<sockaddr_in6*>(a->ifa_addr)->sin6_addr, buf, sizeof buf);
    if (buf[0] && std::string(buf).find('%') == std::string::npos) out.push_back(buf);
  }
  freeifaddrs(list);
  return out;
}

// Compares without stopping at the first difference, so the time does not tell how much matched
// (only whether the length did).
bool equal_constant_time(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

}  // namespace

bool is_loopback_host(const std::string& host) {
  if (host == "localhost" || host == "::1" || host == "[::1]") return true;
  in_addr a{};
  return inet_pton(AF_INET, host.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

std::string generate_token() {
  std::random_device rd;  // /dev/urandom on Linux
  std::string t;
  char buf[9];
  for (int i = 0; i < 4; ++i) {
    std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(rd()));
    t += buf;
  }
  return t;
}

RequestGate::RequestGate(const std::string& bind_host, int port, const std::vector<std::string>& extra_hosts,
                         std::string token)
    : token_(std::move(token)), port_(port) {
  std::vector<std::string> names = {"127.0.0.1", "localhost", "::1"};
  if (!wildcard(bind_host)) names.push_back(bind_host);
  if (wildcard(bind_host)) {
    for (const auto& a : interface_addresses()) names.push_back(a);
    char hn[256] = {0};
    if (gethostname(hn, sizeof hn - 1) == 0 && hn[0]) names.push_back(hn);
  }
  names.insert(names.end(), extra_hosts.begin(), extra_hosts.end());
  const std::string p = ":" + std::to_string(port);
  for (const auto& n : names) {
    allowed_.insert(lower(host_form(n)) + p);
    if (port == 80) allowed_.insert(lower(host_form(n)));
  }
}

std::string RequestGate::refuse_host(bool has_host, const std::string& host) const {
  if (!has_host) return "no Host header (the studio answers only requests that name it)";
  if (!allowed_.count(lower(host)))
    return "unexpected Host header '" + host + "' (the studio answers only on its own addresses; "
           "chimera serve --allow-host NAME adds one)";
  return "";
}

std::string RequestGate::refuse_origin(const std::string& origin) const {
  const std::string o = lower(origin);
  if (o.rfind("http://", 0) == 0 && allowed_.count(o.substr(7))) return "";
  return "cross-origin request from '" + origin + "' refused";
}

bool RequestGate::token_matches(const std::string& given) const {
  return !token_.empty() && equal_constant_time(given, token_);
}

std::string RequestGate::cookie_name() const { return "chimera_token_" + std::to_string(port_); }

std::string RequestGate::set_cookie_value() const {
  return cookie_name() + "=" + token_ + "; Path=/; HttpOnly; SameSite=Strict";
}

bool RequestGate::authorized(const std::string& authorization, const std::string& cookie) const {
  if (token_.empty()) return true;
  if (authorization.rfind("Bearer ", 0) == 0 && token_matches(authorization.substr(7))) return true;
  // Cookie: a=1; chimera_token_PORT=T; b=2
  const std::string key = cookie_name() + "=";
  for (std::size_t at = 0; at < cookie.size();) {
    std::size_t end = cookie.find(';', at);
    if (end == std::string::npos) end = cookie.size();
    std::string kv = cookie.substr(at, end - at);
    kv.erase(0, kv.find_first_not_of(' '));
    if (kv.rfind(key, 0) == 0 && token_matches(kv.substr(key.size()))) return true;
    at = end + 1;
  }
  return false;
}

}  // namespace chimera::studio
