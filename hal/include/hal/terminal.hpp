#pragma once
// Terminal queries (progress bars only when a person is watching).

namespace mocapi::hal {

// True when file descriptor fd (0 stdin, 1 stdout, 2 stderr) is a terminal.
[[nodiscard]] bool isTerminal(int fd);

} // namespace mocapi::hal
