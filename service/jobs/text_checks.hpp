#pragma once
// Checks on request text that the JSON and CSV parsers would get wrong or report unsafely:
// UTF-8 well-formedness, and (for JSON) repeated keys and numbers no double can hold.
#include <string>
#include <string_view>

namespace rockdem::jobs {

/// True when `text` is well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool valid_utf8(std::string_view text);

/// Throws a 422 Problem naming the field (as "sample.particles", "list[2]") when an object
/// repeats a key or a number is out of a double's range (1e309); a 400 for text that is not
/// JSON. Other checks (depth, NUL, UTF-8) come first.
void check_json_keys_and_numbers(const std::string& text);

}  // namespace rockdem::jobs
