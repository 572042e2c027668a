// A program compiled for an instruction set beyond the build machine's (tests/CMakeLists.txt adds
// -mavx512fp16 to -march=native), linked with the engine: on a processor without AVX512-FP16 the
// engine's start-up check must refuse it with its message and exit status 1 before main runs.
#include <cstdio>

int main() {
    std::puts("cpu_probe ran");
    return 0;
}
