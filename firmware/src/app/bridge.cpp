#include "app/bridge.hpp"

#include <cerrno>
#include <cinttypes>
#include <csignal>
#include <cstring>
#include <initializer_list>

#include "hal/clock.hpp"
#include "hal/files.hpp"
#include "hal/serial.hpp"
#include "hal/udp.hpp"
#include "hal/web_server.hpp"
#include "mocapi/packet.h"
#include "wire/outputs.hpp"

namespace mocapi::fw {

#ifdef MOCAPI_HAVE_WEB_SERVER

namespace {

volatile std::sig_atomic_t gStop = 0;

extern "C" void onBridgeStop(int)
{
	gStop = 1;
}

} // namespace

bool bridgeAvailable()
{
	return true;
}

int runBridge(const BridgeOptions &opt, std::FILE *log, std::string *err)
{
	if (opt.serial.empty() == opt.udp.empty()) {
		*err = "bridge: give exactly one of --serial DEV[@BAUD], --udp [ADDR:]PORT";
		return 2;
	}
	if (opt.httpPort > 65535) {
		*err = "bridge: --http PORT must be 0..65535";
		return 2;
	}
	hal::SerialPort port;
	hal::UdpReceiver udp;
	std::string source;
	if (!opt.serial.empty()) {
		std::string path;
		uint32_t baud = 0;
		if (!hal::parseSerialSpec(opt.serial, wire::kDefaultBaud, &path, &baud)) {
			*err = "--serial: '" + opt.serial + "' is not DEV or DEV@BAUD";
			return 2;
		}
		if (!port.open(path, baud, err)) {
			*err = "--serial: " + *err;
			return 1;
		}
		source = "serial " + path;
	} else {
		if (!udp.open(opt.udp, err)) {
			*err = "--udp: " + *err;
			return 1;
		}
		source = "udp " + std::to_string(udp.port());
	}

	hal::WebServerOptions wo;
	wo.bindAddress = opt.bind;
	wo.port = uint16_t(opt.httpPort);
	wo.documentRoot = opt.www;
	if (wo.documentRoot.empty()) {
		// Beside the program: the build tree's page (build/X/firmware/mocapi ->
		// build/X/tools/viewer/dist), else an installed one (/usr/bin -> /usr/share/mocapi/viewer).
		const std::string exe = hal::executableDir();
		for (const char *rel : {"/../tools/viewer/dist", "/../share/mocapi/viewer"})
			if (!exe.empty() && hal::isDirectory(exe + rel)) {
				wo.documentRoot = exe + rel;
				break;
			}
		if (wo.documentRoot.empty()) {
			*err = "bridge: no viewer page beside " + (exe.empty() ? std::string("mocapi") : exe) +
			       " (the mocapi_viewer target builds it, with node and npm); give --www DIR";
			return 1;
		}
	}
	hal::WebServer server;
	if (!server.start(wo, err))
		return 1;
	const std::string host = opt.bind == "0.0.0.0" ? "HOST" : opt.bind;
	std::fprintf(log, "bridge: %s -> http://%s:%u/ (viewers on ws://%s:%u/ws)\n", source.c_str(),
		     host.c_str(), unsigned(server.port()), host.c_str(), unsigned(server.port()));
	std::fflush(log);

	gStop = 0;
	std::signal(SIGINT, onBridgeStop);
	std::signal(SIGTERM, onBridgeStop);
	std::signal(SIGPIPE, SIG_IGN);
	mc_deframer d;
	mc_deframer_init(&d);
	uint64_t frames = 0, badFrames = 0;
	uint8_t buf[65536];
	const uint64_t startNs = hal::monotonicNs();
	uint64_t nextStatusNs = startNs;
	int rc = 0;
	while (!gStop) {
		const uint64_t now = hal::monotonicNs();
		if (opt.seconds > 0 && now - startNs >= uint64_t(opt.seconds * 1e9))
			break;
		if (now >= nextStatusNs) {
			const hal::WebServerStats st = server.stats();
			char msg[hal::WebServer::kMaxMessage];
			const int n = std::snprintf(
			    msg, sizeof(msg),
			    "{\"type\":\"status\",\"mono_us\":%" PRIu64 ",\"source\":\"%s\",\"frames\":%" PRIu64
			    ",\"bad_frames\":%" PRIu64 ",\"clients\":%" PRIu64 ",\"dropped\":%" PRIu64 "}",
			    now / 1000, source.c_str(), frames, badFrames, st.clientsNow, st.messagesDropped);
			if (n > 0 && size_t(n) < sizeof(msg))
				server.broadcast(reinterpret_cast<const uint8_t *>(msg), size_t(n), true);
			nextStatusNs = now + 1000000000;
		}
		if (port.isOpen()) {
			if (!port.waitReadable(100))
				continue;
			const long n = port.read(buf, sizeof(buf));
			if (n == -EAGAIN || n == 0)
				continue;
			if (n < 0) {
				*err = std::string("bridge: serial: ") + std::strerror(int(-n));
				rc = 1;
				break;
			}
			for (long i = 0; i < n; ++i) {
				const int r = mc_deframer_push(&d, buf[i]);
				if (r == MC_FRAME) {
					frames++;
					server.broadcast(d.buf, d.len);
				} else if (r < 0) {
					badFrames++;
				}
			}
		} else {
			const long n = udp.receive(buf, sizeof(buf), 100);
			if (n < 0) {
				*err = std::string("bridge: udp: ") + std::strerror(int(-n));
				rc = 1;
				break;
			}
			if (n == 0)
				continue;
			frames++;
			if (!server.broadcast(buf, size_t(n)))
				badFrames++; // a datagram longer than any packet: not forwarded
		}
	}
	std::signal(SIGINT, SIG_DFL);
	std::signal(SIGTERM, SIG_DFL);
	const hal::WebServerStats st = server.stats();
	server.stop();
	std::fprintf(log,
		     "bridge: %" PRIu64 " packets forwarded, %" PRIu64 " bad frames, %" PRIu64
		     " viewers (%" PRIu64 " refused), %" PRIu64 " messages sent, %" PRIu64
		     " dropped for slow viewers\n",
		     frames, badFrames, st.clientsTotal, st.clientsRefused, st.messagesSent, st.messagesDropped);
	return rc;
}

#else

bool bridgeAvailable()
{
	return false;
}

int runBridge(const BridgeOptions &, std::FILE *, std::string *err)
{
	*err = "bridge: this build has no web server (civetweb, libcivetweb-dev, was not found)";
	return 1;
}

#endif

} // namespace mocapi::fw
