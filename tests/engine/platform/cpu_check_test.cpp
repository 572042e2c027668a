// The start-up processor check (engine/src/platform/cpu_check.hpp): the list of build features
// follows the compiler flags, a processor lacking one of them is named in the refusal, and a
// real program built for an extension this processor lacks is refused before main.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstring>
#include <string>
#include <sys/wait.h>

#include "platform/cpu_check.hpp"

using namespace rockdem;

namespace {
bool has_listed(const char* name) {
    for (const char* const* f = kBuildCpuFeatures; *f; ++f)
        if (std::strcmp(*f, name) == 0) return true;
    return false;
}
bool lacks_avx512f(const char* name) { return std::strcmp(name, "avx512f") != 0 && std::strcmp(name, "fma") != 0; }
}  // namespace

TEST_CASE("the build feature list follows the compiler flags and this processor has them all", "[platform]") {
#ifdef __AVX2__
    CHECK(has_listed("avx2"));
#else
    CHECK_FALSE(has_listed("avx2"));
#endif
#ifdef __AVX512F__
    CHECK(has_listed("avx512f"));
#else
    CHECK_FALSE(has_listed("avx512f"));
#endif
    if (ROCKDEM_TEST_NATIVE && cpu_has_feature("avx2")) CHECK(has_listed("avx2"));
    const char* missing[64];
    CHECK(missing_cpu_features(kBuildCpuFeatures, cpu_has_feature, missing, 64) == 0);
}

TEST_CASE("a processor without a build feature is refused with the missing names", "[platform]") {
    const char* required[] = {"sse4.2", "avx2", "fma", "avx512f", nullptr};
    const char* missing[8];
    REQUIRE(missing_cpu_features(required, lacks_avx512f, missing, 8) == 2);
    CHECK(std::string(missing[0]) == "fma");
    CHECK(std::string(missing[1]) == "avx512f");
    char message[512];
    format_cpu_refusal(missing, 2, message, sizeof message);
    const std::string m = message;
    CHECK(m.find("(fma, avx512f)") != std::string::npos);
    CHECK(m.find("ROCKDEM_NATIVE=OFF") != std::string::npos);
    char small[16];
    format_cpu_refusal(missing, 2, small, sizeof small);
    CHECK(std::strlen(small) == 15);
}

#ifdef ROCKDEM_CPU_PROBE
TEST_CASE("a program built for instructions this processor lacks stops before main with the message",
          "[platform]") {
    FILE* pipe = popen(ROCKDEM_CPU_PROBE " 2>&1", "r");
    REQUIRE(pipe != nullptr);
    std::string out;
    char buf[256];
    while (std::fgets(buf, sizeof buf, pipe)) out += buf;
    const int status = pclose(pipe);
    REQUIRE(WIFEXITED(status));
    INFO(out);
    if (cpu_has_feature("avx512fp16")) {
        CHECK(WEXITSTATUS(status) == 0);
        CHECK(out.find("cpu_probe ran") != std::string::npos);
    } else {
        CHECK(WEXITSTATUS(status) == 1);
        CHECK(out.find("lacks (avx512fp16") != std::string::npos);
        CHECK(out.find("cpu_probe ran") == std::string::npos);
    }
}
#endif
