#include "weaver/experiments/base64.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace weaver::experiments {
namespace {

TEST(Base64Test, Rfc4648Vectors) {
  const std::pair<std::string, std::string> cases[] = {{"", ""},
                                                       {"f", "Zg=="},
                                                       {"fo", "Zm8="},
                                                       {"foo", "Zm9v"},
                                                       {"foob", "Zm9vYg=="},
                                                       {"fooba", "Zm9vYmE="},
                                                       {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, coded] : cases) {
    EXPECT_EQ(EncodeBase64(plain.data(), plain.size()), coded);
    const auto back = DecodeBase64(coded);
    EXPECT_EQ(std::string(back.begin(), back.end()), plain);
  }
}

TEST(Base64Test, RejectsBadInputWithItsPosition) {
  EXPECT_THROW(DecodeBase64("Zm9"), std::runtime_error);
  try {
    DecodeBase64("Zm9v*mFy");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("offset 4"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace weaver::experiments
