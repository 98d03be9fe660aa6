// The log's levels, the SAEGT_LOG_LEVEL fallback and its one-line errors.
#include "log.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "saegt/core/error.hpp"

namespace saegt::log {
namespace {

TEST(Log, ParsesEveryLevelByNameAndNothingElse) {
  for (const Level l :
       {Level::kTrace, Level::kDebug, Level::kInfo, Level::kWarn, Level::kError, Level::kOff}) {
    EXPECT_EQ(parse_level(name(l)), l) << name(l);
  }
  for (const char* bad : {"", "INFO", "warning", "err", "fatal", " info", "3"}) {
    EXPECT_FALSE(parse_level(bad).has_value()) << "'" << bad << "'";
  }
}

TEST(Log, TheOptionWinsOverTheEnvironmentWhichWinsOverInfo) {
  ::unsetenv("SAEGT_LOG_LEVEL");
  EXPECT_EQ(resolve_level(std::nullopt), Level::kInfo);
  ::setenv("SAEGT_LOG_LEVEL", "", 1);
  EXPECT_EQ(resolve_level(std::nullopt), Level::kInfo);  // empty: as if unset
  ::setenv("SAEGT_LOG_LEVEL", "debug", 1);
  EXPECT_EQ(resolve_level(std::nullopt), Level::kDebug);
  EXPECT_EQ(resolve_level(std::string("error")), Level::kError);
  ::unsetenv("SAEGT_LOG_LEVEL");
}

TEST(Log, ABadLevelNamesItsSourceAndTheLevels) {
  ::unsetenv("SAEGT_LOG_LEVEL");
  try {
    resolve_level(std::string("loud"));
    FAIL() << "accepted --log-level loud";
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--log-level"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'loud'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("trace, debug, info, warn, error, off"), std::string::npos)
        << e.what();
  }
  ::setenv("SAEGT_LOG_LEVEL", "verbose", 1);
  try {
    resolve_level(std::nullopt);
    FAIL() << "accepted SAEGT_LOG_LEVEL=verbose";
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("SAEGT_LOG_LEVEL"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'verbose'"), std::string::npos) << e.what();
  }
  ::unsetenv("SAEGT_LOG_LEVEL");
}

TEST(Log, WritesOneLinePerRecordAtOrAboveItsLevel) {
  init("log-test", Level::kWarn);
  EXPECT_FALSE(enabled(Level::kInfo));
  EXPECT_TRUE(enabled(Level::kWarn));
  EXPECT_TRUE(enabled(Level::kError));
  EXPECT_FALSE(enabled(Level::kOff));
  ::testing::internal::CaptureStderr();
  info("not written");
  warn("two\nlines");
  error("third");
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err.find("not written"), std::string::npos) << err;
  EXPECT_NE(err.find(" log-test warn: two lines\n"), std::string::npos) << err;
  EXPECT_NE(err.find(" log-test error: third\n"), std::string::npos) << err;
  // Two records, two lines, each stamped "YYYY-MM-DDTHH:MM:SS.mmmZ ".
  ASSERT_EQ(std::count(err.begin(), err.end(), '\n'), 2) << err;
  EXPECT_EQ(err[4], '-');
  EXPECT_EQ(err[10], 'T');
  EXPECT_EQ(err[23], 'Z');
  init("log-test", Level::kOff);
  ::testing::internal::CaptureStderr();
  error("nothing at off");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

}  // namespace
}  // namespace saegt::log
