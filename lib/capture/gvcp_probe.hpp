#pragma once
// A quick "is this GigE Vision device still there?" check for the Aravis backend.
// Aravis 0.8 notices a dead camera only through its heartbeat (control-lost after
// ~7.5 s) and its own register reads block 2.5 s each (5 retries x 500 ms, not
// tunable in 0.8.26), far from the ~3 s within which capture must stop. This sends
// one GVCP READREG of the bootstrap Version register (0x0000; any application
// may read it, even while another one has control) from a socket of its own and
// waits briefly for the acknowledge. On a LAN or loopback a dead camera process
// answers with ICMP port-unreachable, which the connected socket reports at once.
#include <chrono>
#include <string>

namespace noctua::capture {

// True when the device at `address` (dotted IPv4, GVCP port 3956) acknowledged a
// register read within `tries` attempts of `timeout` each.
bool gvcp_device_answers(const std::string& address, int tries = 3,
                         std::chrono::milliseconds timeout = std::chrono::milliseconds(200));

}  // namespace noctua::capture
