#include "http/static_files.hpp"

#include <fstream>
#include <iterator>

namespace rockdem::http {

namespace {

namespace fs = std::filesystem;

/// The media type of a page file, or "" for a file the page does not need.
std::string media_type_of(const fs::path& p) {
    static const std::map<std::string, std::string> types = {
        {".html", "text/html"},       {".js", "text/javascript"}, {".mjs", "text/javascript"},
        {".css", "text/css"},         {".svg", "image/svg+xml"},  {".png", "image/png"},
        {".ico", "image/x-icon"},     {".woff2", "font/woff2"},   {".webp", "image/webp"}};
    auto it = types.find(p.extension().string());
    return it == types.end() ? std::string() : it->second;
}

bool hidden(const fs::path& relative) {
    for (const auto& part : relative) {
        auto s = part.string();
        if (s.empty() || s.front() == '.' || s == "node_modules") return true;
    }
    return false;
}

/// Adds the page files under `dir` at URL prefix `prefix` ("/" or "/vendor/x/").
void add_tree(std::map<std::string, StaticFile>& files, const fs::path& dir, const std::string& prefix) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return;
    for (fs::recursive_directory_iterator it(dir, fs::directory_options::none, ec), end; !ec && it != end;
         it.increment(ec)) {
        auto relative = it->path().lexically_relative(dir);
        if (hidden(relative)) {
            if (it->is_directory(ec)) it.disable_recursion_pending();
            continue;
        }
        if (!it->is_regular_file(ec)) continue;
        auto type = media_type_of(it->path());
        if (type.empty()) continue;
        files[prefix + relative.generic_string()] = {it->path(), type};
    }
}

}  // namespace

StaticFiles StaticFiles::scan(const fs::path& web_dir) {
    StaticFiles s;
    add_tree(s.files_, web_dir, "/");
    // The vendored libraries the page loads, from the npm install beside it.
    add_tree(s.files_, web_dir / "node_modules" / "uplot" / "dist", "/vendor/uplot/");
    add_tree(s.files_, web_dir / "node_modules" / "three" / "build", "/vendor/three/");
    return s;
}

std::optional<StaticFile> StaticFiles::find(const std::string& url) const {
    auto it = files_.find(url == "/" ? "/index.html" : url);
    if (it == files_.end()) return std::nullopt;
    return it->second;
}

bool read_whole_file(const fs::path& path, std::string& out) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return !in.bad();
}

}  // namespace rockdem::http
