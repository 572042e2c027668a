#include "jobs/text_checks.hpp"

#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include <nlohmann/json.hpp>

#include "jobs/problem.hpp"

namespace rockdem::jobs {

bool valid_utf8(std::string_view text) {
    std::size_t k = 0;
    const std::size_t n = text.size();
    while (k < n) {
        auto c = static_cast<unsigned char>(text[k]);
        if (c < 0x80) {
            ++k;
            continue;
        }
        int extra = 0;
        uint32_t cp = 0;
        if (c >= 0xC2 && c <= 0xDF) extra = 1, cp = c & 0x1F;
        else if (c >= 0xE0 && c <= 0xEF) extra = 2, cp = c & 0x0F;
        else if (c >= 0xF0 && c <= 0xF4) extra = 3, cp = c & 0x07;
        else return false;
        if (k + extra >= n) return false;
        for (int e = 1; e <= extra; ++e) {
            auto cc = static_cast<unsigned char>(text[k + e]);
            if ((cc & 0xC0) != 0x80) return false;
            cp = (cp << 6) | (cc & 0x3F);
        }
        if ((extra == 2 && cp < 0x800) || (extra == 3 && cp < 0x10000) || cp > 0x10FFFF ||
            (cp >= 0xD800 && cp <= 0xDFFF))
            return false;
        k += extra + 1;
    }
    return true;
}

namespace {

/// Where the parser is: one frame per open object or array.
struct Frame {
    bool object = true;
    std::set<std::string> keys;
    std::string key;        ///< the object's current key
    std::size_t index = 0;  ///< the array's next element
};

std::string field_of(const std::vector<Frame>& frames) {
    std::string out;
    for (const auto& f : frames) {
        if (f.object) {
            if (f.key.empty()) continue;
            out += (out.empty() ? "" : ".") + f.key;
        } else {
            out += "[" + std::to_string(f.index) + "]";
        }
    }
    return out.empty() ? "body" : out;
}

}  // namespace

void check_json_keys_and_numbers(const std::string& text) {
    using json = nlohmann::json;
    std::vector<Frame> frames;
    auto element_done = [&] {
        if (!frames.empty() && !frames.back().object) ++frames.back().index;
    };
    json::parser_callback_t callback = [&](int, json::parse_event_t event, json& parsed) {
        switch (event) {
        case json::parse_event_t::object_start: frames.push_back({true, {}, {}, 0}); break;
        case json::parse_event_t::array_start: frames.push_back({false, {}, {}, 0}); break;
        case json::parse_event_t::object_end:
        case json::parse_event_t::array_end:
            if (!frames.empty()) frames.pop_back();
            element_done();
            break;
        case json::parse_event_t::key: {
            auto key = parsed.get<std::string>();
            auto& f = frames.back();
            f.key = key;
            if (!f.keys.insert(key).second)
                throw unprocessable("the body repeats a key", {{field_of(frames), "appears more than once"}});
            break;
        }
        case json::parse_event_t::value:
            element_done();
            break;
        }
        return true;  // keep every event: a discarded container would hide its end event
    };
    try {
        json::parse(text, callback);
    } catch (const json::out_of_range&) {
        // The lexer refuses a number no double holds, after the key it belongs to was seen.
        throw unprocessable("a number in the body is out of range",
                            {{field_of(frames), "is too large for a double-precision number"}});
    } catch (const json::parse_error&) {
        // Reported by the configuration parser with its position; nothing to add here.
    }
}

}  // namespace rockdem::jobs
