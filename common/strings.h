// String functions shared by the command-line tools.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sph {

// `s` without leading and trailing blanks (space, tab, CR).
std::string trimBlanks(std::string_view s);

enum class EmptyFields { Keep, Drop };
// Splits at `sep` and trims every field. "" gives no fields; with Keep, "a,,b" gives three and a
// trailing separator one empty last field (so a caller can report it); Drop leaves empty ones out.
std::vector<std::string> splitTrimmed(std::string_view s, char sep, EmptyFields empty);

// The whole of s as a decimal double (std::from_chars, an optional leading '+'); false for empty
// text, trailing characters or a value out of range.
bool parseDouble(std::string_view s, double& v);

// printf "%.*g": 17 significant digits (the default) round-trip every double.
std::string fmtDouble(double v, int significantDigits = 17);

// The last `digits` (1..16) lower-case hex digits of v, zero-padded.
std::string hex64(uint64_t v, int digits = 16);
// Text of a file quoted for a message: at most `maxBytes` bytes, in single quotes, bytes outside
// printable ASCII as \xNN (no message carries control characters or a megabyte of a binary file).
std::string quotedForMessage(std::string_view s, size_t maxBytes = 40);
// s in single quotes for /bin/sh (each ' written as '\''), for commands run through system().
std::string shellQuote(std::string_view s);

}  // namespace sph
