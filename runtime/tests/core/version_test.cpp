// The version macros (generated from project(VERSION)) and the linked library's version string.
#include "probekit/runtime/core/version.h"

#include <string>

#include <gtest/gtest.h>

namespace probekit {
namespace {

static_assert(PROBEKIT_VERSION_MAJOR >= 0 && PROBEKIT_VERSION_MINOR >= 0 && PROBEKIT_VERSION_PATCH >= 0);

TEST(Version, MacrosMatchTheLinkedLibrary) {
  const std::string numbers = std::to_string(PROBEKIT_VERSION_MAJOR) + "." + std::to_string(PROBEKIT_VERSION_MINOR) +
                              "." + std::to_string(PROBEKIT_VERSION_PATCH);
  EXPECT_EQ(numbers, PROBEKIT_VERSION_STRING);
  EXPECT_EQ(std::string(version_string()), PROBEKIT_VERSION_STRING);
}

}  // namespace
}  // namespace probekit
