// One component of fulcrum alone: its umbrella header, and no header of a library it does not need.
#include <cstdio>

#include FULCRUM_UMBRELLA
#include <fulcrum/core/version.hpp>

#if defined(NLOHMANN_JSON_VERSION_MAJOR) && !defined(FULCRUM_ALLOW_nlohmann_json)
#error "the component included nlohmann/json.hpp without needing nlohmann_json"
#endif
#if defined(SODIUM_VERSION_STRING) && !defined(FULCRUM_ALLOW_sodium)
#error "the component included sodium.h without needing libsodium"
#endif
#if defined(YAML_CPP_API) && !defined(FULCRUM_ALLOW_yaml_cpp)
#error "the component included yaml-cpp without needing it"
#endif
#if defined(CHOLMOD_MAIN_VERSION) && !defined(FULCRUM_ALLOW_CHOLMOD)
#error "the component included cholmod.h without needing CHOLMOD"
#endif

int main() {
  std::printf("fulcrum %s: component alone\n", fulcrum::versionString());
  return 0;
}
