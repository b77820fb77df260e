#pragma once
// A scene text with one passage replaced: the suites' way to make a bad or a
// varied scene from a good one. The passage must be there (a failure says
// which was not).
#include <gtest/gtest.h>

#include <string>

namespace talus::test {

inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

}  // namespace talus::test
