#pragma once
// Pieces of JSON text for talus' machine-readable output (inspect --json,
// runout.json): valid JSON whatever the text holds.
#include <string>
#include <vector>

namespace talus::io {

// `text` as a JSON string literal: quotes, backslashes and control
// characters escaped.
std::string json_string(const std::string& text);

// {"error": MESSAGES[0] ..., "messages": [...]}: a refusal, for a command
// asked for JSON.
std::string json_error(const std::string& what, const std::vector<std::string>& messages);

}  // namespace talus::io
