#pragma once
// The request head (request line and header fields) as the transport reads it before any
// handler runs: parsed strictly, with the checks that must hold whatever the route — sizes,
// UTF-8 in the target and in header values, no NUL or encoded separator in the path, one
// unambiguous body framing (Content-Length or chunked, never both), one Host (required in
// HTTP/1.1) and at most one of each header whose repetition is ambiguous (Authorization,
// Idempotency-Key, Content-Type).
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rockdem::http {

struct HeadLimits {
    std::size_t max_request_line = 8 * 1024;
    std::size_t max_head_bytes = 16 * 1024;  ///< request line + every header line
    std::size_t max_headers = 100;
    std::size_t max_header_line = 8 * 1024;  ///< one header field line (httplib's own limit)
};

/// A head the transport refuses: the status to answer and what was wrong.
struct HeadError {
    int status;
    std::string detail;
    std::string field;  ///< the offending part ("path", "query", a header name, ...)
};

struct RequestHead {
    std::string method;
    std::string target;   ///< as sent: path and query, percent-encoded
    std::string version;  ///< "HTTP/1.1" or "HTTP/1.0"
    std::vector<std::pair<std::string, std::string>> headers;
    std::string path;     ///< decoded path
    bool chunked = false;
    std::optional<std::size_t> content_length;

    /// The first value of a header (names compared case-insensitively).
    std::optional<std::string> header(std::string_view name) const;
};

/// Where the head in `buffer` ends (the offset just after its blank line), or npos while it
/// is incomplete. Leading blank lines (between pipelined requests) belong to no head.
std::size_t find_head_end(std::string_view buffer);

/// Parses a complete head (the text up to and including its blank line). Throws HeadError.
RequestHead parse_request_head(std::string_view head, const HeadLimits& limits);

/// Percent-decodes `text` ('+' as space when `plus_is_space`); nullopt for a malformed escape.
std::optional<std::string> percent_decode(std::string_view text, bool plus_is_space);

/// Case-insensitive ASCII equality.
bool iequals(std::string_view a, std::string_view b);

}  // namespace rockdem::http
