/// libFuzzer harness: the run configuration as `weaver run --config FILE --set K=V` reads it
/// (LoadWeaverConfig, commands.cc): the input up to its first NUL byte is the file's text, each
/// NUL-separated piece after it one --set override. With overrides the text goes through
/// ApplyConfigOverrides first, as LoadWeaverConfig does. The readers promise a ConfigError for
/// every bad file or override (common/config.h); any other exception, a crash, a hang or a
/// sanitizer report is a finding, and so is a config that loads but does not print to YAML
/// that loads back to the same values.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "weaver/common/config.h"
#include "weaver/experiments/weaver_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using weaver::experiments::WeaverConfig;
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = input.find('\0');
  const std::string text = input.substr(0, nul);
  std::vector<std::string> overrides;
  for (std::size_t begin = nul; begin != std::string::npos;) {
    const std::size_t end = input.find('\0', begin + 1);
    overrides.push_back(input.substr(begin + 1, end == std::string::npos ? end : end - begin - 1));
    begin = end;
  }
  try {
    const std::string loaded =
        overrides.empty() ? text : weaver::ApplyConfigOverrides(text, overrides, "--set");
    const WeaverConfig config = weaver::LoadConfigText<WeaverConfig>(loaded, "fuzz.yaml");
    // The printed config loads back and prints the same (ConfigWriter's promise).
    const std::string printed = weaver::ConfigToYaml(config);
    const std::string again =
        weaver::ConfigToYaml(weaver::LoadConfigText<WeaverConfig>(printed, "printed"));
    if (again != printed) std::abort();
  } catch (const weaver::ConfigError&) {
    // The promised error for a bad file or override.
  }
  return 0;
}
