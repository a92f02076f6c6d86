// hal::WebServer on civetweb: civetweb runs the listening socket, HTTP file serving and the
// WebSocket handshakes in its own worker threads (one per connection); each WebSocket
// client here gets a bounded queue and one writer thread (web_server.hpp).
#include "hal/web_server.hpp"

#ifdef MOCAPI_HAVE_WEB_SERVER

#include <sys/stat.h>

#include <algorithm>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

#include <civetweb.h>

namespace mocapi::hal {

namespace {

struct Client {
	mg_connection *conn = nullptr;
	std::mutex m;
	std::condition_variable cv;
	// Ring of kQueueDepth messages: slots[(head + i) % depth], i < count.
	std::vector<uint8_t> slots;
	size_t len[WebServer::kQueueDepth] = {};
	bool text[WebServer::kQueueDepth] = {};
	size_t head = 0, count = 0;
	bool closing = false;
	bool dead = false; // a write failed or timed out: no more writes
	std::thread writer;
};

} // namespace

struct WebServer::Impl {
	mg_context *ctx = nullptr;
	WebServerOptions opt;
	uint16_t port = 0;
	mutable std::mutex m; // clients and the counters below
	std::vector<Client *> clients;
	WebServerStats st;

	void writerLoop(Client *c)
	{
		uint8_t buf[kMaxMessage];
		for (;;) {
			size_t n;
			bool text;
			{
				std::unique_lock<std::mutex> lk(c->m);
				c->cv.wait(lk, [c] { return c->closing || (c->count > 0 && !c->dead); });
				if (c->closing)
					return;
				const size_t i = c->head;
				n = c->len[i];
				text = c->text[i];
				std::memcpy(buf, &c->slots[i * kMaxMessage], n);
				c->head = (c->head + 1) % kQueueDepth;
				c->count--;
			}
			const int r = mg_websocket_write(c->conn,
							 text ? MG_WEBSOCKET_OPCODE_TEXT : MG_WEBSOCKET_OPCODE_BINARY,
							 reinterpret_cast<const char *>(buf), n);
			std::lock_guard<std::mutex> g(this->m);
			if (r <= 0) {
				std::lock_guard<std::mutex> lk(c->m);
				c->dead = true;
				st.writeFailures++;
			} else {
				st.messagesSent++;
			}
		}
	}

	static int onConnect(const mg_connection *, void *user)
	{
		Impl *self = static_cast<Impl *>(user);
		std::lock_guard<std::mutex> g(self->m);
		if (self->clients.size() >= self->opt.maxClients) {
			self->st.clientsRefused++;
			return 1; // refuse
		}
		return 0;
	}

	static void onReady(mg_connection *conn, void *user)
	{
		Impl *self = static_cast<Impl *>(user);
		Client *c = new Client;
		c->conn = conn;
		c->slots.resize(kQueueDepth * kMaxMessage);
		mg_set_user_connection_data(conn, c);
		c->writer = std::thread([self, c] { self->writerLoop(c); });
		std::lock_guard<std::mutex> g(self->m);
		self->clients.push_back(c);
		self->st.clientsTotal++;
		self->st.clientsNow = self->clients.size();
	}

	static int onData(mg_connection *, int, char *, size_t, void *)
	{
		return 1; // keep the connection; what viewers send is ignored
	}

	static void onClose(const mg_connection *conn, void *user)
	{
		Impl *self = static_cast<Impl *>(user);
		Client *c = static_cast<Client *>(mg_get_user_connection_data(conn));
		if (!c)
			return;
		{
			std::lock_guard<std::mutex> g(self->m);
			self->clients.erase(std::remove(self->clients.begin(), self->clients.end(), c),
					    self->clients.end());
			self->st.clientsNow = self->clients.size();
		}
		{
			std::lock_guard<std::mutex> lk(c->m);
			c->closing = true;
		}
		c->cv.notify_all();
		c->writer.join();
		delete c;
	}
};

WebServer::WebServer() = default;

WebServer::~WebServer()
{
	stop();
}

bool WebServer::start(const WebServerOptions &opt, std::string *err)
{
	stop();
	struct stat sb {};
	if (::stat(opt.documentRoot.c_str(), &sb) != 0 || !S_ISDIR(sb.st_mode)) {
		*err = "web server: '" + opt.documentRoot + "' is not a directory";
		return false;
	}
	impl_ = std::make_unique<Impl>();
	impl_->opt = opt;
	mg_init_library(0);
	// civetweb's syntax: ADDR:PORT for IPv4, [ADDR]:PORT for IPv6 (where civetweb was built
	// with IPv6: Debian 12's is not).
	const bool v6 = opt.bindAddress.find(':') != std::string::npos;
	if (v6 && !mg_check_feature(8)) {
		*err = "web server: this civetweb has no IPv6; bind an IPv4 address";
		impl_.reset();
		return false;
	}
	const std::string ports = (v6 ? "[" + opt.bindAddress + "]" : opt.bindAddress) + ":" + std::to_string(opt.port);
	// One civetweb worker per connection: the WebSocket clients, plus a few for HTTP.
	const std::string threads = std::to_string(opt.maxClients + 4);
	const std::string timeout = std::to_string(kWriteTimeoutMs);
	const char *options[] = {"listening_ports",   ports.c_str(),
				 "document_root",     opt.documentRoot.c_str(),
				 "num_threads",       threads.c_str(),
				 "request_timeout_ms", timeout.c_str(),
				 "websocket_timeout_ms", timeout.c_str(),
				 "enable_websocket_ping_pong", "yes",
				 "enable_directory_listing", "no",
				 nullptr};
	mg_callbacks cb{};
	impl_->ctx = mg_start(&cb, impl_.get(), options);
	if (!impl_->ctx) {
		*err = "web server: cannot listen on " + ports + " (in use, or not a local address?)";
		impl_.reset();
		return false;
	}
	mg_set_websocket_handler(impl_->ctx, "/ws", Impl::onConnect, Impl::onReady, Impl::onData,
				 Impl::onClose, impl_.get());
	mg_server_port sp[4] = {};
	const int np = mg_get_server_ports(impl_->ctx, 4, sp);
	impl_->port = np > 0 ? uint16_t(sp[0].port) : opt.port;
	return true;
}

void WebServer::stop()
{
	if (!impl_)
		return;
	if (impl_->ctx)
		mg_stop(impl_->ctx); // closes every connection (onClose joins its writer)
	impl_.reset();
}

uint16_t WebServer::port() const
{
	return impl_ ? impl_->port : 0;
}

bool WebServer::broadcast(const uint8_t *data, size_t n, bool text)
{
	if (!impl_ || n > kMaxMessage)
		return false;
	std::lock_guard<std::mutex> g(impl_->m);
	for (Client *c : impl_->clients) {
		{
			std::lock_guard<std::mutex> lk(c->m);
			if (c->count == kQueueDepth) {
				// Full: the oldest message goes, the newest is kept.
				c->head = (c->head + 1) % kQueueDepth;
				c->count--;
				impl_->st.messagesDropped++;
			}
			const size_t i = (c->head + c->count) % kQueueDepth;
			std::memcpy(&c->slots[i * kMaxMessage], data, n);
			c->len[i] = n;
			c->text[i] = text;
			c->count++;
		}
		c->cv.notify_one();
		impl_->st.messagesQueued++;
	}
	return true;
}

WebServerStats WebServer::stats() const
{
	if (!impl_)
		return {};
	std::lock_guard<std::mutex> g(impl_->m);
	return impl_->st;
}

} // namespace mocapi::hal

#endif // MOCAPI_HAVE_WEB_SERVER
