#pragma once
// The listening end of the daemon's notification socket (hal/notify.hpp) for the tests that
// run mocapi: a datagram socket in the abstract namespace, non-blocking and close-on-exec.
#include <string>

namespace mocapi::test {

// Binds a socket to `name`, written as mocapi.conf writes it ("@..." where the '@' stands for
// the leading zero byte of an abstract address). The descriptor, or -1 with errno set.
[[nodiscard]] int bindNotifySocket(const std::string &name);

} // namespace mocapi::test
