// hal::WebServer on loopback: files served over HTTP, every broadcast reaching each
// WebSocket client in order, the client limit, and a client that never reads: its queue
// drops the oldest messages while broadcast() stays fast and the other client gets all.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <netinet/in.h>
#include <arpa/inet.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <civetweb.h>

#include "hal/web_server.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace mocapi;
namespace fs = std::filesystem;

struct Received {
	std::mutex m;
	std::vector<std::string> binary;
	std::atomic<int> text{0};
};

int onData(mg_connection *, int flags, char *data, size_t n, void *user)
{
	Received *r = static_cast<Received *>(user);
	const int op = flags & 0x0f;
	if (op == MG_WEBSOCKET_OPCODE_BINARY) {
		std::lock_guard<std::mutex> g(r->m);
		r->binary.emplace_back(data, n);
	} else if (op == MG_WEBSOCKET_OPCODE_TEXT) {
		r->text++;
	}
	return 1;
}

mg_connection *connectClient(uint16_t port, Received *r)
{
	char err[256] = {};
	return mg_connect_websocket_client("127.0.0.1", port, 0, err, sizeof(err), "/ws", nullptr, onData, nullptr, r);
}

// A raw TCP client that completes the WebSocket handshake and then never reads.
int stalledClient(uint16_t port)
{
	const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
	const int small = 4096;
	::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof(small));
	sockaddr_in a{};
	a.sin_family = AF_INET;
	a.sin_port = htons(port);
	a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	if (::connect(fd, reinterpret_cast<sockaddr *>(&a), sizeof(a)) != 0)
		return -1;
	const std::string req = "GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
				"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
	if (::write(fd, req.data(), req.size()) != ssize_t(req.size()))
		return -1;
	char buf[512];
	const ssize_t n = ::read(fd, buf, sizeof(buf) - 1); // the 101 response
	if (n <= 0 || std::strncmp(buf, "HTTP/1.1 101", 12) != 0)
		return -1;
	return fd;
}

template <typename F> bool waitUntil(F f, int ms = 5000)
{
	for (int i = 0; i < ms / 10; ++i) {
		if (f())
			return true;
		std::this_thread::sleep_for(std::chrono::milliseconds(10));
	}
	return f();
}

class WebServerTest : public ::testing::Test {
protected:
	void SetUp() override
	{
		root_ = mocapi::test::freshTempDir("web");
		std::ofstream(root_ / "index.html") << "<p>viewer</p>";
		hal::WebServerOptions o;
		o.port = 0;
		o.documentRoot = root_.string();
		o.maxClients = 2;
		std::string err;
		ASSERT_TRUE(server_.start(o, &err)) << err;
		ASSERT_NE(server_.port(), 0);
	}
	void TearDown() override
	{
		server_.stop();
		fs::remove_all(root_);
	}
	fs::path root_;
	hal::WebServer server_;
};

TEST_F(WebServerTest, ServesFiles)
{
	char err[256] = {};
	mg_connection *c = mg_download("127.0.0.1", server_.port(), 0, err, sizeof(err), "GET /index.html HTTP/1.0\r\n\r\n");
	ASSERT_NE(c, nullptr) << err;
	const mg_response_info *ri = mg_get_response_info(c);
	EXPECT_EQ(ri->status_code, 200);
	char body[64] = {};
	EXPECT_EQ(mg_read(c, body, sizeof(body) - 1), 13);
	EXPECT_STREQ(body, "<p>viewer</p>");
	mg_close_connection(c);
}

TEST_F(WebServerTest, EveryClientGetsEveryMessageInOrderUpToTheLimit)
{
	Received a, b, c;
	mg_connection *ca = connectClient(server_.port(), &a);
	mg_connection *cb = connectClient(server_.port(), &b);
	ASSERT_NE(ca, nullptr);
	ASSERT_NE(cb, nullptr);
	ASSERT_TRUE(waitUntil([&] { return server_.stats().clientsNow == 2; }));
	mg_connection *cc = connectClient(server_.port(), &c); // over maxClients
	EXPECT_EQ(cc, nullptr);
	EXPECT_EQ(server_.stats().clientsRefused, 1u);
	// Bursts of half a queue, each sent once both clients have everything before it: a client
	// that keeps up loses nothing, however late a loaded machine runs the writer threads.
	const size_t kBurst = hal::WebServer::kQueueDepth / 2;
	for (size_t i = 0; i < 200; ++i) {
		const std::string m = "packet " + std::to_string(i);
		ASSERT_TRUE(server_.broadcast(reinterpret_cast<const uint8_t *>(m.data()), m.size()));
		if ((i + 1) % kBurst == 0 || i + 1 == 200) {
			ASSERT_TRUE(waitUntil([&] {
				std::lock_guard<std::mutex> ga(a.m), gb(b.m);
				return a.binary.size() == i + 1 && b.binary.size() == i + 1;
			})) << "after message " << i;
		}
	}
	EXPECT_EQ(server_.stats().messagesDropped, 0u);
	for (int i = 0; i < 200; ++i) {
		EXPECT_EQ(a.binary[i], "packet " + std::to_string(i));
		EXPECT_EQ(b.binary[i], "packet " + std::to_string(i));
	}
	const uint8_t big[hal::WebServer::kMaxMessage + 1] = {};
	EXPECT_FALSE(server_.broadcast(big, sizeof(big)));
	mg_close_connection(ca);
	mg_close_connection(cb);
	EXPECT_TRUE(waitUntil([&] { return server_.stats().clientsNow == 0; }));
}

TEST_F(WebServerTest, AStalledClientLosesItsOldestMessagesAndSlowsNobody)
{
	Received a;
	const int stalled = stalledClient(server_.port());
	ASSERT_GE(stalled, 0);
	mg_connection *ca = connectClient(server_.port(), &a);
	ASSERT_NE(ca, nullptr);
	ASSERT_TRUE(waitUntil([&] { return server_.stats().clientsNow == 2; }));
	// 20000 x 500 bytes = 10 MB, far more than the stalled socket's buffers hold.
	std::vector<uint8_t> m(500, 0x5a);
	double worstMs = 0;
	const int kN = 20000;
	for (int i = 0; i < kN; ++i) {
		std::memcpy(m.data(), &i, sizeof(i));
		const auto t0 = std::chrono::steady_clock::now();
		ASSERT_TRUE(server_.broadcast(m.data(), m.size()));
		worstMs = std::max(worstMs, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
		if (i % 50 == 0)
			std::this_thread::sleep_for(std::chrono::milliseconds(1));
	}
	// The reading client ends with the newest message.
	ASSERT_TRUE(waitUntil([&] {
		std::lock_guard<std::mutex> g(a.m);
		int last = -1;
		if (!a.binary.empty())
			std::memcpy(&last, a.binary.back().data(), sizeof(last));
		return last == kN - 1;
	}));
	const hal::WebServerStats st = server_.stats();
	std::printf("reading client: %zu of %d messages; dropped %llu (all clients); worst broadcast %.3f ms\n",
		    a.binary.size(), kN, (unsigned long long)st.messagesDropped, worstMs);
	EXPECT_GT(st.messagesDropped, 0u);
	EXPECT_LT(worstMs, 50.0);                   // broadcast() never waits for a socket
	// Messages arrive in order, with gaps only where the reader's own queue overflowed.
	int prev = -1;
	for (const std::string &s : a.binary) {
		int v;
		std::memcpy(&v, s.data(), sizeof(v));
		EXPECT_GT(v, prev);
		prev = v;
	}
	::close(stalled);
	mg_close_connection(ca);
}

} // namespace
