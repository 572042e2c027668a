#include "http/request_head.hpp"

#include "jobs/text_checks.hpp"

#include <cctype>
#include <algorithm>
#include <charconv>
#include <cstdint>

namespace rockdem::http {

using jobs::valid_utf8;

namespace {

bool is_token_char(unsigned char c) {
    if (std::isalnum(c)) return true;
    switch (c) {
    case '!': case '#': case '$': case '%': case '&': case '\'': case '*': case '+': case '-': case '.':
    case '^': case '_': case '`': case '|': case '~': return true;
    default: return false;
    }
}

bool is_token(std::string_view s) {
    if (s.empty()) return false;
    for (unsigned char c : s)
        if (!is_token_char(c)) return false;
    return true;
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
}

/// Splits `head` into lines (CRLF or LF), without the terminators.
std::vector<std::string_view> lines_of(std::string_view head) {
    std::vector<std::string_view> out;
    while (!head.empty()) {
        auto nl = head.find('\n');
        if (nl == std::string_view::npos) nl = head.size();
        auto line = head.substr(0, nl);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        out.push_back(line);
        head.remove_prefix(std::min(nl + 1, head.size()));
    }
    return out;
}

void check_target(RequestHead& h) {
    const std::string& t = h.target;
    if (t.empty() || t.front() != '/') throw HeadError{400, "the request target must be an absolute path", "path"};
    auto q = t.find('?');
    std::string_view raw_path = std::string_view(t).substr(0, q);
    // Encoded separators and NUL would let a decoded path mean something the router never saw.
    for (std::size_t k = 0; k + 2 < raw_path.size(); ++k) {
        if (raw_path[k] != '%') continue;
        std::string code{static_cast<char>(std::toupper(static_cast<unsigned char>(raw_path[k + 1]))),
                         static_cast<char>(std::toupper(static_cast<unsigned char>(raw_path[k + 2])))};
        if (code == "2F" || code == "5C" || code == "00")
            throw HeadError{400, "the path contains an encoded '/', '\\' or NUL (%" + code + ")", "path"};
    }
    if (raw_path.find('\\') != std::string_view::npos)
        throw HeadError{400, "the path contains a backslash", "path"};
    auto path = percent_decode(raw_path, false);
    if (!path) throw HeadError{400, "the path has a malformed percent-escape", "path"};
    if (!valid_utf8(*path)) throw HeadError{400, "the path is not valid UTF-8", "path"};
    for (unsigned char c : *path)
        if (c < 0x20 || c == 0x7f) throw HeadError{400, "the path contains a control character", "path"};
    h.path = *path;
    if (q == std::string::npos) return;
    std::string_view query = std::string_view(t).substr(q + 1);
    while (!query.empty()) {
        auto amp = query.find('&');
        auto part = query.substr(0, amp);
        auto eq = part.find('=');
        auto name = percent_decode(part.substr(0, eq), true);
        std::optional<std::string> value = eq == std::string_view::npos ? std::string() : percent_decode(part.substr(eq + 1), true);
        if (!name || !value) throw HeadError{400, "the query has a malformed percent-escape", "query"};
        if (!valid_utf8(*name) || !valid_utf8(*value))
            throw HeadError{400, "the query is not valid UTF-8", "query"};
        if (name->find('\0') != std::string::npos || value->find('\0') != std::string::npos)
            throw HeadError{400, "the query contains a NUL byte", "query"};
        if (amp == std::string_view::npos) break;
        query.remove_prefix(amp + 1);
    }
}

void check_framing(RequestHead& h) {
    int lengths = 0;
    int codings = 0;
    for (const auto& [name, value] : h.headers) {
        if (iequals(name, "Content-Length")) {
            ++lengths;
            std::size_t n = 0;
            auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), n);
            if (value.empty() || ec != std::errc() || ptr != value.data() + value.size())
                throw HeadError{400, "Content-Length must be a decimal byte count", "Content-Length"};
            if (h.content_length && *h.content_length != n)
                throw HeadError{400, "conflicting Content-Length headers", "Content-Length"};
            h.content_length = n;
        } else if (iequals(name, "Transfer-Encoding")) {
            ++codings;
            if (!iequals(value, "chunked"))
                throw HeadError{501, "only the chunked transfer coding is supported, not '" + value + "'",
                                "Transfer-Encoding"};
            h.chunked = true;
        }
    }
    if (codings > 1) throw HeadError{400, "more than one Transfer-Encoding header", "Transfer-Encoding"};
    // Both framings at once is the classic request-smuggling ambiguity: refuse it.
    if (h.chunked && lengths > 0)
        throw HeadError{400, "a request must not carry both Content-Length and Transfer-Encoding", "Transfer-Encoding"};
}

/// RFC 9112 §3.2: an HTTP/1.1 request has exactly one Host; a repeated Authorization (which
/// token counts?), Idempotency-Key or Content-Type would mean what the first or the last says,
/// depending on who reads it.
void check_single_fields(const RequestHead& h) {
    for (const char* name : {"Host", "Authorization", "Idempotency-Key", "Content-Type"}) {
        std::size_t n = 0;
        for (const auto& [k, v] : h.headers) n += iequals(k, name) ? 1 : 0;
        if (n > 1) throw HeadError{400, std::string("more than one ") + name + " header", name};
        if (n == 0 && h.version == "HTTP/1.1" && std::string_view(name) == "Host")
            throw HeadError{400, "an HTTP/1.1 request needs a Host header", "Host"};
    }
}

}  // namespace

bool iequals(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t k = 0; k < a.size(); ++k)
        if (std::tolower(static_cast<unsigned char>(a[k])) != std::tolower(static_cast<unsigned char>(b[k]))) return false;
    return true;
}

std::optional<std::string> RequestHead::header(std::string_view name) const {
    for (const auto& [n, v] : headers)
        if (iequals(n, name)) return v;
    return std::nullopt;
}

std::size_t find_head_end(std::string_view buffer) {
    std::size_t start = 0;
    while (start < buffer.size() && (buffer[start] == '\r' || buffer[start] == '\n')) ++start;
    for (std::size_t k = start; k < buffer.size(); ++k) {
        if (buffer[k] != '\n') continue;
        if (k + 1 < buffer.size() && buffer[k + 1] == '\n') return k + 2;
        if (k + 2 < buffer.size() && buffer[k + 1] == '\r' && buffer[k + 2] == '\n') return k + 3;
    }
    return std::string_view::npos;
}

std::optional<std::string> percent_decode(std::string_view text, bool plus_is_space) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t k = 0; k < text.size(); ++k) {
        char c = text[k];
        if (c == '%') {
            if (k + 2 >= text.size()) return std::nullopt;
            int v = 0;
            auto [ptr, ec] = std::from_chars(text.data() + k + 1, text.data() + k + 3, v, 16);
            if (ec != std::errc() || ptr != text.data() + k + 3) return std::nullopt;
            out.push_back(static_cast<char>(v));
            k += 2;
        } else if (c == '+' && plus_is_space) {
            out.push_back(' ');
        } else {
            out.push_back(c);
        }
    }
    return out;
}

RequestHead parse_request_head(std::string_view head, const HeadLimits& limits) {
    while (!head.empty() && (head.front() == '\r' || head.front() == '\n')) head.remove_prefix(1);
    if (head.size() > limits.max_head_bytes)
        throw HeadError{431, "the request head is larger than " + std::to_string(limits.max_head_bytes) + " bytes", "headers"};
    auto lines = lines_of(head);
    if (lines.empty()) throw HeadError{400, "empty request", "request line"};
    std::string_view line = lines.front();
    if (line.size() > limits.max_request_line)
        throw HeadError{414, "the request line is longer than " + std::to_string(limits.max_request_line) + " bytes", "path"};
    RequestHead h;
    auto sp1 = line.find(' ');
    auto sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
    if (sp2 == std::string_view::npos || line.find(' ', sp2 + 1) != std::string_view::npos)
        throw HeadError{400, "the request line must be 'METHOD /path HTTP/1.1'", "request line"};
    h.method = std::string(line.substr(0, sp1));
    h.target = std::string(line.substr(sp1 + 1, sp2 - sp1 - 1));
    h.version = std::string(line.substr(sp2 + 1));
    if (!is_token(h.method)) throw HeadError{400, "the method is not a token", "method"};
    if (h.version != "HTTP/1.1" && h.version != "HTTP/1.0")
        throw HeadError{505, "only HTTP/1.1 and HTTP/1.0 are served", "version"};
    for (std::size_t k = 1; k < lines.size(); ++k) {
        std::string_view l = lines[k];
        if (l.empty()) break;  // the blank line that ends the head
        if (l.size() > limits.max_header_line)
            throw HeadError{431, "a header line is longer than " + std::to_string(limits.max_header_line) + " bytes",
                            "headers"};
        if (l.front() == ' ' || l.front() == '\t')
            throw HeadError{400, "folded header lines are not accepted", "headers"};
        auto colon = l.find(':');
        if (colon == std::string_view::npos) throw HeadError{400, "a header line has no ':'", "headers"};
        std::string name(l.substr(0, colon));
        if (!is_token(name)) throw HeadError{400, "a header name is not a token", "headers"};
        std::string value(trim(l.substr(colon + 1)));
        for (unsigned char c : value)
            if ((c < 0x20 && c != '\t') || c == 0x7f)
                throw HeadError{400, "the header '" + name + "' contains a control character", name};
        if (!valid_utf8(value)) throw HeadError{400, "the header '" + name + "' is not valid UTF-8", name};
        h.headers.emplace_back(std::move(name), std::move(value));
        if (h.headers.size() > limits.max_headers)
            throw HeadError{431, "more than " + std::to_string(limits.max_headers) + " header fields", "headers"};
    }
    check_target(h);
    check_framing(h);
    check_single_fields(h);
    return h;
}

}  // namespace rockdem::http
