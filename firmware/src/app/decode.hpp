#pragma once
// `mocapi decode`: reads pose packets (PROTOCOL.md) from a serial line, a UDP port or a
// capture file, prints them as the poses CSV's columns plus seq,state, and counts what
// went wrong on the way.
#include <cstdint>
#include <cstdio>
#include <string>

namespace mocapi::fw {

struct DecodeOptions {
	std::string serial;      // "DEV[@BAUD]"
	std::string udp;         // "PORT" or "ADDR:PORT" (a local address or a multicast group)
	std::string file;        // a capture file (the serial byte stream)
	std::string capturePath; // save the raw bytes received (UDP: each datagram COBS-framed)
	uint64_t count = 0;      // stop after this many pose packets (0 = no limit)
	double idleSeconds = 0;  // live sources: stop after this long without a packet (0 = never)
};

struct DecodeStats {
	uint64_t packets = 0;        // valid pose packets printed
	uint64_t crcErrors = 0;
	uint64_t gaps = 0;           // places where seq jumped forward
	uint64_t missing = 0;        // sequence numbers skipped in those jumps
	uint64_t outOfOrder = 0;     // seq not after the previous one (repeats, sender restarts)
	uint64_t unknownTypes = 0;   // good CRC, version 1, a type other than pose
	uint64_t unknownVersions = 0;
	uint64_t malformed = 0;      // bad COBS, too long, too short, bad magic/counts/fields
};

// The CSV header of decode's output (ends with '\n').
[[nodiscard]] std::string decodeCsvHeader();

// Returns the process exit code; rows go to `out`, "listening" and the counts to `log`.
[[nodiscard]] int runDecode(const DecodeOptions &opt, std::FILE *out, std::FILE *log,
			    DecodeStats *stats, std::string *err);

} // namespace mocapi::fw
