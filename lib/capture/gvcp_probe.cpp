#include "capture/gvcp_probe.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdint>

namespace noctua::capture {

namespace {

constexpr uint16_t kGvcpPort = 3956;
constexpr uint8_t kGvcpKey = 0x42;          // first byte of every GVCP command
constexpr uint8_t kAckRequired = 0x01;      // flags: the device must acknowledge
constexpr uint16_t kReadRegCmd = 0x0080;
constexpr uint16_t kReadRegAck = 0x0081;
constexpr uint32_t kVersionRegister = 0x0000;

class Socket {
 public:
  Socket() : fd_(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0)) {}
  ~Socket() {
    if (fd_ >= 0) ::close(fd_);
  }
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  int fd() const { return fd_; }

 private:
  int fd_;
};

void put16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v >> 8);
  p[1] = static_cast<uint8_t>(v);
}
uint16_t get16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }

}  // namespace

bool gvcp_device_answers(const std::string& address, int tries, std::chrono::milliseconds timeout) {
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(kGvcpPort);
  if (::inet_pton(AF_INET, address.c_str(), &to.sin_addr) != 1) return false;
  Socket s;
  // Connected, so that an ICMP port-unreachable surfaces as ECONNREFUSED.
  if (s.fd() < 0 || ::connect(s.fd(), reinterpret_cast<const sockaddr*>(&to), sizeof to) != 0) return false;
  static std::atomic<uint16_t> next_id{1};
  for (int attempt = 0; attempt < tries; ++attempt) {
    uint16_t id = next_id.fetch_add(1);
    if (id == 0) id = next_id.fetch_add(1);  // request id 0 is invalid
    std::array<uint8_t, 12> cmd{};
    cmd[0] = kGvcpKey;
    cmd[1] = kAckRequired;
    put16(&cmd[2], kReadRegCmd);
    put16(&cmd[4], 4);  // payload: one register address
    put16(&cmd[6], id);
    cmd[8] = static_cast<uint8_t>(kVersionRegister >> 24);
    cmd[9] = static_cast<uint8_t>(kVersionRegister >> 16);
    cmd[10] = static_cast<uint8_t>(kVersionRegister >> 8);
    cmd[11] = static_cast<uint8_t>(kVersionRegister);
    if (::send(s.fd(), cmd.data(), cmd.size(), 0) < 0) return false;  // ECONNREFUSED from an earlier try
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      pollfd p{s.fd(), POLLIN, 0};
      const int n = ::poll(&p, 1, static_cast<int>(left.count()));
      if (n <= 0) break;
      std::array<uint8_t, 64> ack{};
      const ssize_t got = ::recv(s.fd(), ack.data(), ack.size(), 0);
      if (got < 0) return false;  // ECONNREFUSED: nothing listens at the address any more
      // Any status counts: a device that answers at all is alive.
      if (got >= 8 && get16(&ack[2]) == kReadRegAck && get16(&ack[6]) == id) return true;
    }
  }
  return false;
}

}  // namespace noctua::capture
