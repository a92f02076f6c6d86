#pragma once
// `mocapi bridge`: forwards the pose packets of a serial line or a UDP port to web viewers
// (tools/viewer) over WebSocket and serves the viewer page itself over HTTP.
//
// Every packet becomes one binary WebSocket message holding the raw packet (the UDP form:
// serial frames are COBS-decoded first; frames are forwarded whatever their CRC, so each
// viewer counts CRC errors itself). Once a second a text message
//   {"type":"status","mono_us":N,"source":"...","frames":N,"bad_frames":N,"clients":N,"dropped":N}
// gives the bridge's CLOCK_MONOTONIC (for end-to-end latency when t_us is on the same clock,
// as on the live board) and its counters. hal::WebServer keeps viewers independent.
#include <cstdint>
#include <cstdio>
#include <string>

namespace mocapi::fw {

struct BridgeOptions {
	std::string serial;         // "DEV[@BAUD]"
	std::string udp;            // "PORT" or "ADDR:PORT"; 0 picks a free port
	unsigned httpPort = 8080;   // 0 picks a free port
	std::string bind = "127.0.0.1";
	std::string www;            // the viewer's built page (empty: beside the program, bridge.cpp)
	double seconds = 0;         // stop after this long (0 = until SIGINT/SIGTERM)
};

// True when this build has the bridge (civetweb was found).
[[nodiscard]] bool bridgeAvailable();

// Returns the process exit code. "listening" lines and the final counts go to `log`.
[[nodiscard]] int runBridge(const BridgeOptions &opt, std::FILE *log, std::string *err);

} // namespace mocapi::fw
