#pragma once
// The words of BeamKernelPath (beam_kernel_name, the benchmarks' --kernel): its one name table,
// in the enum's order. Apart from beam_stage.hpp so that only its two readers include it.
#include <array>
#include <string_view>

#include "beam/beam_stage.hpp"
#include "rockdem/enum_names.hpp"

namespace rockdem {
template <>
struct EnumNames<BeamKernelPath> {
    static constexpr std::array<std::string_view, 3> names{"batched", "reference", "single"};
};
}  // namespace rockdem
