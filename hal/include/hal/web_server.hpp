#pragma once
// A small HTTP + WebSocket server (civetweb, Debian's libcivetweb-dev) for `mocapi bridge`:
// serves the files of one directory over HTTP and sends every broadcast() message to each
// WebSocket client connected to /ws.
//
// A slow viewer never slows the others or the caller: broadcast() only copies the message
// into each client's own bounded queue (kQueueDepth messages) and returns; one writer thread
// per client drains its queue. When a client's queue is full its OLDEST message is dropped
// (the newest wins) and counted. civetweb's read/write timeout is kWriteTimeoutMs; a client
// whose write fails gets no more messages.
//
// Memory: per client kQueueDepth x kMaxMessage bytes (16 x 512 = 8 KiB) allocated when it
// connects; broadcast() allocates nothing.
//
// Built only where civetweb is found (MOCAPI_HAVE_WEB_SERVER); cross builds without it in
// their sysroot leave `mocapi bridge` out.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace mocapi::hal {

struct WebServerOptions {
	std::string bindAddress = "127.0.0.1"; // "0.0.0.0" = every IPv4 interface; IPv6 where civetweb has it
	uint16_t port = 8080;                  // 0 picks a free port (see WebServer::port())
	std::string documentRoot;              // served at /; must be a directory
	unsigned maxClients = 16;              // WebSocket clients at once (more are refused)
};

struct WebServerStats {
	uint64_t clientsNow = 0;
	uint64_t clientsTotal = 0;
	uint64_t clientsRefused = 0;
	uint64_t messagesQueued = 0;   // broadcast() x clients at that moment
	uint64_t messagesSent = 0;
	uint64_t messagesDropped = 0;  // oldest messages replaced in a full client queue
	uint64_t writeFailures = 0;    // clients whose write failed (closed, or timed out)
};

class WebServer {
public:
	static constexpr size_t kQueueDepth = 16;
	static constexpr size_t kMaxMessage = 512;
	static constexpr int kWriteTimeoutMs = 5000;

	WebServer();
	~WebServer();
	WebServer(const WebServer &) = delete;
	WebServer &operator=(const WebServer &) = delete;

	[[nodiscard]] bool start(const WebServerOptions &opt, std::string *err);
	void stop();
	[[nodiscard]] uint16_t port() const;

	// Queues one message for every connected client (binary, or text when `text`).
	// Messages longer than kMaxMessage are refused (false).
	bool broadcast(const uint8_t *data, size_t n, bool text = false);
	[[nodiscard]] WebServerStats stats() const;

	struct Impl;

private:
	std::unique_ptr<Impl> impl_;
};

} // namespace mocapi::hal
