#pragma once
// The one name table of each enum whose words leave the engine: the configuration's (the JSON
// configuration, the store and the output, docs/model.md §13), a break's mode and a progress
// phase (the store's columns, the API). An enum's value is its index in the table.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rockdem/events.hpp"
#include "rockdem/params.hpp"

namespace rockdem {

template <class E>
struct EnumNames;

template <>
struct EnumNames<BeamNetwork> {
    static constexpr std::array<std::string_view, 3> names{"contact", "delaunay", "regular"};
};
template <>
struct EnumNames<BeamTheory> {
    static constexpr std::array<std::string_view, 2> names{"euler-bernoulli", "timoshenko"};
};
template <>
struct EnumNames<TimeMode> {
    static constexpr std::array<std::string_view, 2> names{"literal", "physical"};
};
template <>
struct EnumNames<WaveSpeedSource> {
    static constexpr std::array<std::string_view, 2> names{"measured", "affine"};
};
template <>
struct EnumNames<Driving> {
    static constexpr std::array<std::string_view, 2> names{"constant", "adiabatic"};
};
template <>
struct EnumNames<BreakMode> {
    static constexpr std::array<std::string_view, 2> names{"stretch", "bend"};
};
template <>
struct EnumNames<Phase> {
    static constexpr std::array<std::string_view, 4> names{"preparing", "bonding", "loading", "done"};
};

/// The word for a value.
template <class E>
std::string name_of(E value) {
    return std::string(EnumNames<E>::names[static_cast<std::size_t>(value)]);
}

/// The word as a C string (the table's words are string literals, so null-terminated).
template <class E>
const char* c_name_of(E value) {
    return EnumNames<E>::names[static_cast<std::size_t>(value)].data();
}

/// The value for a word, or nothing.
template <class E>
std::optional<E> enum_from_name(std::string_view word) {
    const auto& names = EnumNames<E>::names;
    for (std::size_t k = 0; k < names.size(); ++k)
        if (names[k] == word) return static_cast<E>(k);
    return std::nullopt;
}

/// Every word, in the enum's order.
template <class E>
std::vector<std::string> enum_names() {
    return {EnumNames<E>::names.begin(), EnumNames<E>::names.end()};
}

}  // namespace rockdem
