#include "cli/report_site.hpp"

#include <fstream>
#include <iterator>
#include <system_error>

#include <stdexcept>

namespace chute::cli::report {

namespace fs = std::filesystem;

std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string page(const std::string& title, const std::string& root, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
         "<title>" +
         escape(title) +
         "</title>\n"
         "<link rel=\"stylesheet\" href=\"" +
         root +
         "assets/report.css\">\n"
         "<script src=\"" +
         root +
         "assets/report.js\" defer></script>\n"
         "</head>\n<body>\n<nav><a href=\"" +
         root +
         "index.html\">Runs</a> "
         "<a href=\"" +
         root +
         "lineage.html\">Lineage</a> "
         "<a href=\"" +
         root +
         "campaigns.html\">Campaigns</a> "
         "<a href=\"" +
         root + "compare.html\">Compare</a></nav>\n<main>\n" + body +
         "\n</main>\n</body>\n</html>\n";
}

void replace_file(const fs::path& target, const std::string& bytes) {
  fs::create_directories(target.parent_path());
  const fs::path temp = target.parent_path() / (".tmp-" + target.filename().string());
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(temp, ec);
      throw std::runtime_error("cannot write " + temp.string() + " (disk full?)");
    }
  }
  fs::rename(temp, target);
}

Site::Site(fs::path root) : root_(std::move(root)) {
  fs::create_directories(root_);
}

bool Site::exists(const std::string& relative) const {
  std::error_code ec;
  return fs::is_regular_file(root_ / relative, ec);
}

void Site::write(const std::string& relative, const std::string& text) {
  const fs::path target = root_ / relative;
  {
    std::ifstream in(target, std::ios::binary);
    if (in) {
      const std::string old((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (old == text) {
        ++unchanged_;
        return;
      }
    }
  }
  replace_file(target, text);
  ++written_;
}

void Site::copy(const fs::path& source, const std::string& relative) {
  const fs::path target = root_ / relative;
  std::error_code ec;
  if (fs::is_regular_file(target, ec) && fs::file_size(target) == fs::file_size(source) &&
      fs::last_write_time(target) == fs::last_write_time(source)) {
    ++unchanged_;
    return;
  }
  std::ifstream in(source, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) throw std::runtime_error("cannot read " + source.string());
  replace_file(target, bytes);
  fs::last_write_time(target, fs::last_write_time(source));
  ++written_;
}

}  // namespace chute::cli::report
