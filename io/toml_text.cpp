// TOML text checked before it is parsed (io/toml_text.hpp).
#include "io/toml_text.hpp"

namespace talus::io {

TextPlace non_ascii_outside_strings(const std::string& text) {
  enum class In { Code, Comment, Basic, Literal, MultiBasic, MultiLiteral } in = In::Code;
  int line = 1, column = 0;
  auto starts = [&](std::size_t k, const char* token) { return text.compare(k, 3, token) == 0; };
  // A quote opens a string only where TOML lets one start: a key at a line's
  // start or after '.', a value after '=', '[', ',' or '{' (blanks between).
  // Elsewhere (after a digit, say) the text is no TOML and toml++ reads no
  // string there either, so what follows stays code.
  char last = '\n';  // the last character of code that is not blank
  auto string_may_open = [&] {
    return last == '\n' || last == '.' || last == '=' || last == '[' || last == ',' || last == '{';
  };
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    ++column;
    if (c == '\n') {
      ++line;
      column = 0;
      if (in == In::Comment) in = In::Code;
      if (in == In::Code) last = '\n';
      continue;
    }
    switch (in) {
      case In::Code:
        if (static_cast<unsigned char>(c) >= 0x80) return {line, column};
        if (c == '#') in = In::Comment;
        else if ((c == '"' || c == '\'') && !string_may_open()) last = c;
        else if (starts(k, "\"\"\"")) in = In::MultiBasic, k += 2, column += 2;
        else if (starts(k, "'''")) in = In::MultiLiteral, k += 2, column += 2;
        else if (c == '"') in = In::Basic;
        else if (c == '\'') in = In::Literal;
        else if (c != ' ' && c != '\t' && c != '\r') last = c;
        if (in == In::Basic || in == In::Literal || in == In::MultiBasic || in == In::MultiLiteral)
          last = '"';  // after the string, a key or a value has been seen
        break;
      case In::Comment: break;
      case In::Basic:
        if (c == '\\') ++k, ++column;  // an escaped character, the quote too
        else if (c == '"') in = In::Code;
        break;
      case In::Literal:
        if (c == '\'') in = In::Code;
        break;
      case In::MultiBasic:
        if (c == '\\') ++k, ++column;
        else if (starts(k, "\"\"\"")) in = In::Code, k += 2, column += 2;
        break;
      case In::MultiLiteral:
        if (starts(k, "'''")) in = In::Code, k += 2, column += 2;
        break;
    }
  }
  return {};
}

}  // namespace talus::io
