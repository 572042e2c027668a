#pragma once
// The page's own files, listed once when the service starts: the files of the web directory
// with a page media type (HTML, JavaScript, CSS, images, fonts), outside `node_modules` and
// hidden entries, plus the vendored libraries the page loads (uPlot's dist/ as /vendor/uplot/).
// Nothing else under the directory (package.json, node_modules, README.md) is ever served.
#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace rockdem::http {

struct StaticFile {
    std::filesystem::path path;
    std::string media_type;
};

class StaticFiles {
public:
    /// Lists the page's files under `web_dir` ("/" serves index.html).
    static StaticFiles scan(const std::filesystem::path& web_dir);
    /// The file served at the decoded URL path `url`, if any.
    std::optional<StaticFile> find(const std::string& url) const;
    std::size_t size() const { return files_.size(); }

private:
    std::map<std::string, StaticFile> files_;
};

/// Reads a whole file; false when it cannot be read.
bool read_whole_file(const std::filesystem::path& path, std::string& out);

}  // namespace rockdem::http
