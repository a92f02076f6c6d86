// GPIO lines through libgpiod (hal/gpio.hpp). MOCAPI_GPIOD_API comes from hal/CMakeLists.txt:
// 1 for libgpiod 1.x (uAPI v1 requests), 2 for libgpiod 2.x (uAPI v2), 0 for none.
//
// Chips are listed from /dev/gpiochip* in numeric order and matched on their name
// ("gpiochip3") or label ("pinctrl-bcm2711", "gpio-sim.0-node0"); among the chips that match,
// the first one that has a line of the wanted name is used. Line numbers never appear in a
// spec, so a board file survives a kernel that numbers its chips differently.
//
// Edge events carry the kernel's timestamp of the interrupt. libgpiod 2.x asks for
// CLOCK_MONOTONIC explicitly; the uAPI v1 that libgpiod 1.x uses stamps events with
// CLOCK_MONOTONIC since Linux 5.7 (Debian 12 and Raspberry Pi OS bookworm ship 6.1 or later).
// With active-low set, the kernel reports logical levels and edges: a rising edge is a change
// to active.
#include "hal/gpio.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <utility>
#include <vector>

#include <dirent.h>
#include <poll.h>

#if MOCAPI_GPIOD_API != 0
#include <gpiod.h>
#endif

namespace mocapi::hal {

namespace {

std::string lineWhat(const GpioLineSpec &spec)
{
	return "GPIO line '" + spec.line + "' on chip '" + spec.chip + "'";
}

bool fail(std::string *err, std::string what)
{
	if (err)
		*err = std::move(what);
	return false;
}

// In-process lines for boards without GPIO (boards/host-sim: chip = fake): the output keeps
// its level, the input is never pressed and has no events (pollFd -1: poll() skips it).
class FakeOutput final : public GpioOutput {
public:
	bool set(bool active, std::string *) override
	{
		level_ = active;
		return true;
	}

private:
	bool level_ = false;
};

class FakeInput final : public GpioInput {
public:
	int pollFd() const override { return -1; }
	bool readEdge(GpioEdge *, std::string *err) override
	{
		if (err)
			err->clear();
		return false;
	}
	bool value(bool *active, std::string *) override
	{
		*active = false;
		return true;
	}
};

#if MOCAPI_GPIOD_API != 0

// /dev/gpiochipN paths, in the order of N.
std::vector<std::string> chipPaths()
{
	std::vector<std::pair<unsigned long, std::string>> found;
	if (DIR *d = opendir("/dev")) {
		while (const dirent *e = readdir(d)) {
			const char *n = e->d_name;
			if (std::strncmp(n, "gpiochip", 8) != 0 || n[8] < '0' || n[8] > '9')
				continue;
			char *end = nullptr;
			const unsigned long num = std::strtoul(n + 8, &end, 10);
			if (*end == '\0')
				found.emplace_back(num, std::string("/dev/") + n);
		}
		closedir(d);
	}
	std::sort(found.begin(), found.end());
	std::vector<std::string> out;
	for (auto &f : found)
		out.push_back(std::move(f.second));
	return out;
}

std::string errnoText(int e)
{
	std::string s = std::strerror(e);
	if (e == EACCES || e == EPERM)
		s += " (is the user in group gpio?)";
	return s;
}

#endif

#if MOCAPI_GPIOD_API == 1

// The chip and line of a spec; the chip stays open while the line is requested.
struct Found {
	gpiod_chip *chip = nullptr;
	gpiod_line *line = nullptr;
};

bool findLine(const GpioLineSpec &spec, Found *out, std::string *err)
{
	std::string seen;
	bool chipMatched = false;
	int openErrno = 0;
	for (const std::string &path : chipPaths()) {
		gpiod_chip *chip = gpiod_chip_open(path.c_str());
		if (!chip) {
			openErrno = errno;
			continue;
		}
		const std::string name = gpiod_chip_name(chip);
		const std::string label = gpiod_chip_label(chip);
		seen += (seen.empty() ? "" : ", ") + name + " [" + label + "]";
		if (spec.chip == name || spec.chip == label) {
			chipMatched = true;
			if (gpiod_line *line = gpiod_chip_find_line(chip, spec.line.c_str())) {
				*out = {chip, line};
				return true;
			}
		}
		gpiod_chip_close(chip);
	}
	if (chipMatched)
		return fail(err, lineWhat(spec) + ": the chip has no line of that name");
	std::string why = "no GPIO chip named or labelled '" + spec.chip + "'";
	why += seen.empty() ? " (no GPIO chips found)" : " (found: " + seen + ")";
	if (openErrno)
		why += "; some chips could not be opened: " + errnoText(openErrno);
	return fail(err, lineWhat(spec) + ": " + why);
}

int requestFlags(const GpioLineSpec &spec)
{
	int flags = spec.activeLow ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
	switch (spec.bias) {
	case GpioLineSpec::Bias::kAsIs:
		break;
	case GpioLineSpec::Bias::kPullUp:
		flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP;
		break;
	case GpioLineSpec::Bias::kPullDown:
		flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN;
		break;
	case GpioLineSpec::Bias::kDisabled:
		flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE;
		break;
	}
	return flags;
}

bool request(const GpioLineSpec &spec, int type, Found *found, std::string *err)
{
	if (!findLine(spec, found, err))
		return false;
	gpiod_line_request_config cfg{};
	cfg.consumer = spec.consumer.c_str();
	cfg.request_type = type;
	cfg.flags = requestFlags(spec);
	if (gpiod_line_request(found->line, &cfg, 0) != 0) {
		const int e = errno;
		gpiod_chip_close(found->chip);
		return fail(err, lineWhat(spec) + ": request failed: " + errnoText(e));
	}
	return true;
}

class Output1 final : public GpioOutput {
public:
	Output1(const GpioLineSpec &spec, Found f) : what_(lineWhat(spec)), f_(f) {}
	~Output1() override { gpiod_chip_close(f_.chip); }
	bool set(bool active, std::string *err) override
	{
		if (gpiod_line_set_value(f_.line, active ? 1 : 0) == 0)
			return true;
		return fail(err, what_ + ": set failed: " + errnoText(errno));
	}

private:
	std::string what_;
	Found f_;
};

class Input1 final : public GpioInput {
public:
	Input1(const GpioLineSpec &spec, Found f)
	    : what_(lineWhat(spec)), f_(f), fd_(gpiod_line_event_get_fd(f.line))
	{
	}
	~Input1() override { gpiod_chip_close(f_.chip); }
	int pollFd() const override { return fd_; }
	bool readEdge(GpioEdge *edge, std::string *err) override
	{
		if (err)
			err->clear();
		pollfd p{fd_, POLLIN, 0};
		const int n = poll(&p, 1, 0);
		if (n < 0)
			return errno == EINTR
				   ? false
				   : fail(err, what_ + ": poll failed: " + errnoText(errno));
		if (n == 0 || !(p.revents & POLLIN))
			return false;
		gpiod_line_event ev{};
		if (gpiod_line_event_read_fd(fd_, &ev) != 0)
			return fail(err,
				    what_ + ": reading an edge event failed: " + errnoText(errno));
		edge->active = ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE;
		edge->tNs = uint64_t(ev.ts.tv_sec) * 1'000'000'000u + uint64_t(ev.ts.tv_nsec);
		return true;
	}
	bool value(bool *active, std::string *err) override
	{
		const int v = gpiod_line_get_value(f_.line);
		if (v < 0)
			return fail(err, what_ + ": reading the level failed: " + errnoText(errno));
		*active = v != 0;
		return true;
	}

private:
	std::string what_;
	Found f_;
	int fd_;
};

#elif MOCAPI_GPIOD_API == 2

// Owns one libgpiod object and frees it with its own function.
template <typename T, void (*Free)(T *)> struct Owned {
	T *p = nullptr;
	explicit Owned(T *q) : p(q) {}
	~Owned()
	{
		if (p)
			Free(p);
	}
	Owned(const Owned &) = delete;
	Owned &operator=(const Owned &) = delete;
	T *release() { return std::exchange(p, nullptr); }
};
using Chip = Owned<gpiod_chip, gpiod_chip_close>;
using ChipInfo = Owned<gpiod_chip_info, gpiod_chip_info_free>;
using Settings = Owned<gpiod_line_settings, gpiod_line_settings_free>;
using LineConfig = Owned<gpiod_line_config, gpiod_line_config_free>;
using RequestConfig = Owned<gpiod_request_config, gpiod_request_config_free>;

gpiod_line_bias bias(GpioLineSpec::Bias b)
{
	switch (b) {
	case GpioLineSpec::Bias::kPullUp:
		return GPIOD_LINE_BIAS_PULL_UP;
	case GpioLineSpec::Bias::kPullDown:
		return GPIOD_LINE_BIAS_PULL_DOWN;
	case GpioLineSpec::Bias::kDisabled:
		return GPIOD_LINE_BIAS_DISABLED;
	case GpioLineSpec::Bias::kAsIs:
		break;
	}
	return GPIOD_LINE_BIAS_AS_IS;
}

// Requests the line; *offset gets its offset on the chip. Null with *err on failure.
gpiod_line_request *request(const GpioLineSpec &spec, bool output, unsigned *offset,
			    std::string *err)
{
	std::string seen;
	bool chipMatched = false;
	int openErrno = 0;
	for (const std::string &path : chipPaths()) {
		if (!gpiod_is_gpiochip_device(path.c_str()))
			continue;
		Chip chip(gpiod_chip_open(path.c_str()));
		if (!chip.p) {
			openErrno = errno;
			continue;
		}
		ChipInfo info(gpiod_chip_get_info(chip.p));
		if (!info.p) {
			openErrno = errno;
			continue;
		}
		const std::string name = gpiod_chip_info_get_name(info.p);
		const std::string label = gpiod_chip_info_get_label(info.p);
		seen += (seen.empty() ? "" : ", ") + name + " [" + label + "]";
		if (spec.chip != name && spec.chip != label)
			continue;
		chipMatched = true;
		const int off = gpiod_chip_get_line_offset_from_name(chip.p, spec.line.c_str());
		if (off < 0)
			continue;
		*offset = unsigned(off);

		Settings settings(gpiod_line_settings_new());
		LineConfig lineCfg(gpiod_line_config_new());
		RequestConfig reqCfg(gpiod_request_config_new());
		if (!settings.p || !lineCfg.p || !reqCfg.p) {
			fail(err, lineWhat(spec) + ": out of memory");
			return nullptr;
		}
		gpiod_line_settings_set_active_low(settings.p, spec.activeLow);
		bool ok = gpiod_line_settings_set_bias(settings.p, bias(spec.bias)) == 0;
		if (output) {
			ok = ok && gpiod_line_settings_set_direction(
				       settings.p, GPIOD_LINE_DIRECTION_OUTPUT) == 0;
			ok = ok && gpiod_line_settings_set_output_value(
				       settings.p, GPIOD_LINE_VALUE_INACTIVE) == 0;
		} else {
			ok = ok && gpiod_line_settings_set_direction(
				       settings.p, GPIOD_LINE_DIRECTION_INPUT) == 0;
			ok = ok && gpiod_line_settings_set_edge_detection(
				       settings.p, GPIOD_LINE_EDGE_BOTH) == 0;
			ok = ok && gpiod_line_settings_set_event_clock(
				       settings.p, GPIOD_LINE_CLOCK_MONOTONIC) == 0;
		}
		ok = ok &&
		     gpiod_line_config_add_line_settings(lineCfg.p, offset, 1, settings.p) == 0;
		if (!ok) {
			fail(err, lineWhat(spec) + ": line settings rejected: " + errnoText(errno));
			return nullptr;
		}
		gpiod_request_config_set_consumer(reqCfg.p, spec.consumer.c_str());
		gpiod_line_request *req = gpiod_chip_request_lines(chip.p, reqCfg.p, lineCfg.p);
		if (!req)
			fail(err, lineWhat(spec) + ": request failed: " + errnoText(errno));
		return req;
	}
	if (chipMatched) {
		fail(err, lineWhat(spec) + ": the chip has no line of that name");
		return nullptr;
	}
	std::string why = "no GPIO chip named or labelled '" + spec.chip + "'";
	why += seen.empty() ? " (no GPIO chips found)" : " (found: " + seen + ")";
	if (openErrno)
		why += "; some chips could not be opened: " + errnoText(openErrno);
	fail(err, lineWhat(spec) + ": " + why);
	return nullptr;
}

class Output2 final : public GpioOutput {
public:
	Output2(const GpioLineSpec &spec, gpiod_line_request *req, unsigned offset)
	    : what_(lineWhat(spec)), req_(req), offset_(offset)
	{
	}
	~Output2() override { gpiod_line_request_release(req_); }
	bool set(bool active, std::string *err) override
	{
		if (gpiod_line_request_set_value(req_, offset_,
						 active ? GPIOD_LINE_VALUE_ACTIVE
							: GPIOD_LINE_VALUE_INACTIVE) == 0)
			return true;
		return fail(err, what_ + ": set failed: " + errnoText(errno));
	}

private:
	std::string what_;
	gpiod_line_request *req_;
	unsigned offset_;
};

class Input2 final : public GpioInput {
public:
	// Edges read from the kernel in one go, handed out one by one.
	static constexpr size_t kEventBuffer = 16;

	Input2(const GpioLineSpec &spec, gpiod_line_request *req, unsigned offset,
	       gpiod_edge_event_buffer *buf)
	    : what_(lineWhat(spec)), req_(req), offset_(offset), buf_(buf)
	{
	}
	~Input2() override
	{
		gpiod_edge_event_buffer_free(buf_);
		gpiod_line_request_release(req_);
	}
	int pollFd() const override { return gpiod_line_request_get_fd(req_); }
	bool readEdge(GpioEdge *edge, std::string *err) override
	{
		if (err)
			err->clear();
		if (next_ >= count_) {
			const int w = gpiod_line_request_wait_edge_events(req_, 0);
			if (w < 0)
				return errno == EINTR
					   ? false
					   : fail(err, what_ + ": waiting for edges failed: " +
							   errnoText(errno));
			if (w == 0)
				return false;
			const int n = gpiod_line_request_read_edge_events(req_, buf_, kEventBuffer);
			if (n < 0)
				return fail(err, what_ + ": reading edge events failed: " +
						     errnoText(errno));
			count_ = size_t(n);
			next_ = 0;
			if (count_ == 0)
				return false;
		}
		gpiod_edge_event *ev = gpiod_edge_event_buffer_get_event(buf_, next_++);
		edge->active = gpiod_edge_event_get_event_type(ev) == GPIOD_EDGE_EVENT_RISING_EDGE;
		edge->tNs = gpiod_edge_event_get_timestamp_ns(ev);
		return true;
	}
	bool value(bool *active, std::string *err) override
	{
		const gpiod_line_value v = gpiod_line_request_get_value(req_, offset_);
		if (v == GPIOD_LINE_VALUE_ERROR)
			return fail(err, what_ + ": reading the level failed: " + errnoText(errno));
		*active = v == GPIOD_LINE_VALUE_ACTIVE;
		return true;
	}

private:
	std::string what_;
	gpiod_line_request *req_;
	unsigned offset_;
	gpiod_edge_event_buffer *buf_;
	size_t count_ = 0;
	size_t next_ = 0;
};

#endif

bool checkSpec(const GpioLineSpec &spec, std::string *err)
{
	if (spec.chip.empty() || spec.line.empty())
		return fail(err, lineWhat(spec) + ": chip and line must both be named");
	return true;
}

} // namespace

const char *gpioBackend()
{
#if MOCAPI_GPIOD_API == 1
	return "libgpiod 1.x";
#elif MOCAPI_GPIOD_API == 2
	return "libgpiod 2.x";
#else
	return "none (built without libgpiod)";
#endif
}

std::unique_ptr<GpioOutput> openGpioOutput(const GpioLineSpec &spec, std::string *err)
{
	if (!checkSpec(spec, err))
		return nullptr;
	if (spec.chip == kFakeGpioChip)
		return std::make_unique<FakeOutput>();
#if MOCAPI_GPIOD_API == 1
	Found f;
	if (!request(spec, GPIOD_LINE_REQUEST_DIRECTION_OUTPUT, &f, err))
		return nullptr;
	return std::make_unique<Output1>(spec, f);
#elif MOCAPI_GPIOD_API == 2
	unsigned offset = 0;
	gpiod_line_request *req = request(spec, true, &offset, err);
	if (!req)
		return nullptr;
	return std::make_unique<Output2>(spec, req, offset);
#else
	fail(err, lineWhat(spec) +
		      ": mocapi was built without libgpiod (install libgpiod-dev and reconfigure)");
	return nullptr;
#endif
}

std::unique_ptr<GpioInput> openGpioInput(const GpioLineSpec &spec, std::string *err)
{
	if (!checkSpec(spec, err))
		return nullptr;
	if (spec.chip == kFakeGpioChip)
		return std::make_unique<FakeInput>();
#if MOCAPI_GPIOD_API == 1
	Found f;
	if (!request(spec, GPIOD_LINE_REQUEST_EVENT_BOTH_EDGES, &f, err))
		return nullptr;
	return std::make_unique<Input1>(spec, f);
#elif MOCAPI_GPIOD_API == 2
	gpiod_edge_event_buffer *buf = gpiod_edge_event_buffer_new(Input2::kEventBuffer);
	if (!buf) {
		fail(err, lineWhat(spec) + ": out of memory");
		return nullptr;
	}
	unsigned offset = 0;
	gpiod_line_request *req = request(spec, false, &offset, err);
	if (!req) {
		gpiod_edge_event_buffer_free(buf);
		return nullptr;
	}
	return std::make_unique<Input2>(spec, req, offset, buf);
#else
	fail(err, lineWhat(spec) +
		      ": mocapi was built without libgpiod (install libgpiod-dev and reconfigure)");
	return nullptr;
#endif
}

} // namespace mocapi::hal
